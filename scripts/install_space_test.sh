#!/bin/bash
# The install space, checked (make test runs it after the unit tests and rostests):
# `catkin_make install` in the workspace, then, in a clean environment (env -i) that sources only
# <install>/setup.bash, so that neither the source tree nor the devel space is on any path:
#   install      catkin_make install succeeds
#   layout       the core library and headers, the tools, nodes and scripts, the models, config,
#                launch files and LICENSE are installed; the installed CMake files name neither the
#                source tree nor the devel space
#   environment  PATH, LD_LIBRARY_PATH, CMAKE_PREFIX_PATH, ROS_PACKAGE_PATH, PYTHONPATH and
#                PKG_CONFIG_PATH hold nothing of the source tree or the devel space, rospack finds
#                e2dc in the install space, and every installed program and library finds all its
#                shared libraries (ldd), none of them in the build's trees
#   models       e2dc_task_info reads the task's MJCF from <install>/share/e2dc/models, the folder
#                the core finds beside its library at run time (not the source tree's)
#   train        a tiny e2dc_train run of the hopper (MuJoCo) from a folder outside the tree
#   dist_match   e2dc_dist_match on its checkpoint draws the PNG with the installed plotting script
#   roslaunch    roslaunch e2dc train.launch on a fresh master: the three nodes start, none dies,
#                and the learner makes updates (stopped with SIGINT as soon as it has, 90 s at
#                most); with a HOME that has no .ros and ROS_HOME elsewhere (not yet made), the
#                key file (mode 0600) and the run's checkpoint (its folder mode 0700) are in
#                ROS_HOME, where e2dc_checkpoint_info --runs finds it, and HOME is left alone
#   downstream   test/downstream/e2dc_downstream_test, copied into a fresh catkin workspace and
#                built against the install space, runs: it links e2dc_core through
#                find_package(catkin COMPONENTS e2dc), makes the hopper and fills a replay buffer
#   downstream_task  the same package's task library (double_integrator) loaded by the installed
#                e2dc_task_info and e2dc_train (--task_library): the task is the library's, a
#                6000-step training run (seed 0, one thread) lifts the final evaluation return to
#                110 or more (uniformly random actions average about 50), and the run resumes
#                from its checkpoint
# It writes one JUnit testcase per check, a failure carrying the tail of its log, to
# DIR/install_space.xml (scripts/test_summary.py counts them), the whole logs to DIR/install_space/,
# and exits 1 when any check failed.
#   bash scripts/install_space_test.sh [DIR]   (DIR: default <workspace>/build/test_results/e2dc)
# E2DC_WS: the workspace (default build/.ws); CATKIN_ARGS: catkin_make's arguments (the Makefile's);
# JOBS: parallel jobs (default 2). About 20 s on a quiet machine when the workspace is built.
set -uo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="$(cd -P "${E2DC_WS:-$ROOT/build/.ws}" && pwd)" || exit 1
INSTALL="$WS/install"
OUT="${1:-$WS/build/test_results/e2dc}"
ARGS="-DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON"
CATKIN_ARGS="${CATKIN_ARGS:-$ARGS}"  # the same as the Makefile's, or catkin_make reconfigures
JOBS="${JOBS:-2}"

TMP="$(mktemp -d /tmp/e2dc_install_test.XXXXXX)"
RESULTS="$TMP/results"
mkdir -p "$RESULTS" "$TMP/home" "$TMP/run" "$OUT/install_space"
MASTER_URI=""

# Kills, by id, whatever is left of this test's ROS processes: those whose environment names its
# master (a port no one else uses), should roslaunch not have shut them down.
reap() {
  [[ -n "$MASTER_URI" ]] || return 0
  local p
  for p in /proc/[0-9]*; do
    if { tr '\0' '\n' < "$p/environ"; } 2>/dev/null | grep -qx "ROS_MASTER_URI=$MASTER_URI"; then
      kill -KILL "${p#/proc/}" 2>/dev/null
    fi
  done
  return 0
}
trap 'reap; rm -rf "$TMP"' EXIT

# The clean environment: nothing but a minimal PATH, a scratch HOME (without a .ros folder), a
# ROS_HOME elsewhere that does not exist yet, and the install space.
ROS_HOME_DIR="$TMP/elsewhere/ros_home"
CLEAN=(env -i HOME="$TMP/home" ROS_HOME="$ROS_HOME_DIR" PATH=/usr/bin:/bin LANG=C.UTF-8
       /bin/bash --noprofile --norc -c)
in_install() { "${CLEAN[@]}" "source '$INSTALL/setup.bash' && cd '$TMP/run' && $1"; }

N=0
FAILED=0
# The networks of the tool checks: small, one thread.
SMALL="--task hopper --hidden 16 --embed_dim 8 --num_quantiles 8 --batch_size 16 --threads 1"
# record NAME MESSAGE LOG START: MESSAGE empty for a pass.
record() {
  N=$((N + 1))
  local base
  base="$RESULTS/$(printf '%02d' "$N")"
  printf '%s' "$1" > "$base.name"
  printf '%s' "$2" > "$base.message"
  printf '%s' "$((SECONDS - $4))" > "$base.time"
  cp "$3" "$base.log" 2>/dev/null || : > "$base.log"
  cp "$base.log" "$OUT/install_space/$1.log"
  if [[ -z "$2" ]]; then
    echo "install_space_test: $1 ok ($((SECONDS - $4)) s)"
  else
    FAILED=$((FAILED + 1))
    echo "install_space_test: $1 FAILED: $2 ($((SECONDS - $4)) s; log tail:)"
    tail -n 30 "$3" 2>/dev/null | sed 's/^/    /'
  fi
}

# Is path $1 (a search path entry) inside the source tree or the devel space, other than the
# install space (which lives in the workspace, inside the tree)?
outside_install_but_in_tree() {
  local p
  p="$(realpath -m "$1")"
  case "$p/" in
    "$INSTALL"/*) return 1 ;;
    "$WS/devel"/* | "$WS/src"/* | "$ROOT"/*) return 0 ;;
  esac
  return 1
}

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/install.log"
msg=""
# shellcheck disable=SC2086  # CATKIN_ARGS is a list of arguments
(cd "$WS" && catkin_make $CATKIN_ARGS -j"$JOBS" install) > "$log" 2>&1 ||
  msg="catkin_make install failed"
[[ -n "$msg" || -f "$INSTALL/setup.bash" ]] || msg="no $INSTALL/setup.bash was written"
record install "$msg" "$log" $t
INSTALLED=$([[ -z "$msg" ]] && echo 1 || echo 0)

not_run() { record "$1" "not run: catkin_make install failed" /dev/null $SECONDS; }

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/layout.log"
if [[ $INSTALLED == 1 ]]; then
  : > "$log"
  shopt -s nullglob
  want=(lib/libe2dc_core.so lib/libe2dc_render.so share/e2dc/package.xml share/e2dc/LICENSE
        share/e2dc/cmake/e2dcConfig.cmake share/e2dc/cmake/e2dc-extras.cmake
        include/e2dc/Transition.h)
  for f in "$ROOT"/include/e2dc/*/*.h; do want+=("include/e2dc/${f#"$ROOT"/include/e2dc/}"); done
  for f in "$ROOT"/models/* "$ROOT"/config/*.yaml "$ROOT"/config/*/*.yaml "$ROOT"/launch/*.launch \
           "$ROOT"/launch/*/*.launch; do
    want+=("share/e2dc/${f#"$ROOT"/}")
  done
  want+=(lib/e2dc/sim_contract.py)
  programs=(e2dc_train e2dc_task_info e2dc_dist_match e2dc_checkpoint_info e2dc_record sim_node
            agent_node learner_node cartpole_sim.py point_mass_sim.py plot_quantiles.py plot_dist_match.py)
  shopt -u nullglob
  missing=0
  for f in "${want[@]}"; do
    [[ -f "$INSTALL/$f" ]] || { echo "missing: $INSTALL/$f" >> "$log"; missing=$((missing + 1)); }
  done
  for f in "${programs[@]}"; do
    [[ -x "$INSTALL/lib/e2dc/$f" ]] ||
      { echo "missing or not executable: lib/e2dc/$f" >> "$log"; missing=$((missing + 1)); }
  done
  # The installed CMake and pkg-config files must not send other packages to the build's trees.
  grep -n -e "$WS/devel" -e "$WS/src" -e "$ROOT/include" -e "$ROOT/models" \
    "$INSTALL"/share/e2dc/cmake/*.cmake "$INSTALL"/lib/pkgconfig/e2dc.pc >> "$log" 2>&1 &&
    missing=$((missing + 1))
  echo "checked ${#want[@]} files and ${#programs[@]} programs" >> "$log"
  msg=""
  [[ $missing == 0 ]] || msg="$missing of the install space's files are missing or wrong"
  record layout "$msg" "$log" $t
else
  not_run layout
fi

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/environment.log"
if [[ $INSTALLED == 1 ]]; then
  # shellcheck disable=SC2016  # expanded in the clean shell
  in_install 'for v in PATH LD_LIBRARY_PATH CMAKE_PREFIX_PATH ROS_PACKAGE_PATH PYTHONPATH \
                 PKG_CONFIG_PATH; do echo "$v=${!v}"; done; echo "rospack=$(rospack find e2dc)"' \
    > "$log" 2>&1
  bad=0
  while IFS='=' read -r var value; do
    [[ $var == rospack ]] && continue
    IFS=':' read -r -a entries <<< "$value"
    for e in "${entries[@]}"; do
      [[ -n "$e" ]] || continue
      if outside_install_but_in_tree "$e"; then
        echo "in the source tree or devel space: $var entry $e" >> "$log"
        bad=$((bad + 1))
      fi
    done
  done < <(grep -v '^rospack=' "$log")
  # Every installed program and library loads, and none of what it loads is the build's.
  elf=("$INSTALL"/lib/*.so)
  for f in "$INSTALL"/lib/e2dc/*; do [[ $f == *.py ]] || elf+=("$f"); done
  in_install "ldd $(printf '%q ' "${elf[@]}")" > "$TMP/ldd.log" 2>&1
  grep -n "not found" "$TMP/ldd.log" >> "$log" && bad=$((bad + 1))
  while read -r lib; do
    if outside_install_but_in_tree "$lib"; then
      echo "loads a library of the build: $lib" >> "$log"
      bad=$((bad + 1))
    fi
  done < <(sed -n 's/.* => \(\/[^ ]*\) .*/\1/p' "$TMP/ldd.log")
  echo "ldd: ${#elf[@]} programs and libraries" >> "$log"
  msg=""
  grep -qx "rospack=$INSTALL/share/e2dc" "$log" || msg="rospack finds no e2dc in $INSTALL/share"
  [[ $bad == 0 ]] || msg="$bad search path entries or libraries lead into the build's trees"
  record environment "$msg" "$log" $t
else
  not_run environment
fi

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/models.log"
if [[ $INSTALLED == 1 ]]; then
  msg=""
  in_install "'$INSTALL/lib/e2dc/e2dc_task_info' --task hopper" > "$log" 2>&1 ||
    msg="e2dc_task_info --task hopper failed"
  want="$INSTALL/share/e2dc/models/hopper.xml"
  got="$(sed -n 's/^model  *//p' "$log")"
  [[ -n "$msg" || "$got" == "$want" ]] || msg="the hopper's model is '$got', not '$want'"
  record models "$msg" "$log" $t
else
  not_run models
fi

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/train.log"
if [[ $INSTALLED == 1 ]]; then
  msg=""
  in_install "timeout 300 '$INSTALL/lib/e2dc/e2dc_train' $SMALL --steps 200 --warmup_steps 100 \
      --eval_every 0 --checkpoint '$TMP/run/hopper.ckpt'" > "$log" 2>&1 ||
    msg="e2dc_train of the hopper failed (exit status $?)"
  record train "$msg" "$log" $t
else
  not_run train
fi

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/dist_match.log"
if [[ $INSTALLED == 1 && -f "$TMP/run/hopper.ckpt" ]]; then
  # The interpreter given to e2dc_dist_match notes which plotting script it was asked to run.
  printf '#!/bin/bash\necho "plot script: $1"\nexec /usr/bin/python3 "$@"\n' > "$TMP/run/python"
  chmod +x "$TMP/run/python"
  msg=""
  in_install "timeout 300 '$INSTALL/lib/e2dc/e2dc_dist_match' $SMALL \
      --checkpoint '$TMP/run/hopper.ckpt' --rollouts 3 --png '$TMP/run/dist.png' \
      --python '$TMP/run/python'" > "$log" 2>&1 || msg="e2dc_dist_match failed (exit status $?)"
  want="$INSTALL/lib/e2dc/plot_dist_match.py"
  got="$(sed -n 's/^plot script: //p' "$log")"
  [[ -n "$msg" || "$got" == "$want" ]] || msg="the plotting script run was '$got', not '$want'"
  [[ -n "$msg" || -s "$TMP/run/dist.png" ]] || msg="no PNG drawn"
  record dist_match "$msg" "$log" $t
else
  record dist_match "not run: no install space or no checkpoint from the train check" /dev/null $t
fi

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/roslaunch.log"
if [[ $INSTALLED == 1 ]]; then
  port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0))
print(s.getsockname()[1])')"
  MASTER_URI="http://127.0.0.1:$port"
  cat > "$TMP/run/small.yaml" << 'EOF'
hidden: 16
embed_dim: 8
batch_size: 16
num_quantiles: 8
summary_quantiles: 8
target_quantiles: 4
target_actions: 4
ucb_candidates: 4
warmup_steps: 200
push_every: 50
threads: 1
EOF
  # The nodes' lines come as they are logged (line-buffered), so the check can stop the stack as
  # soon as the learner has updated. The process started here ends as timeout, which passes a
  # SIGINT on to roslaunch as a Ctrl-C would (roslaunch then shuts its nodes down) and kills it
  # 30 s later if it has not ended.
  "${CLEAN[@]}" "source '$INSTALL/setup.bash' && cd '$TMP/run' && \
      export ROS_MASTER_URI=$MASTER_URI ROS_IP=127.0.0.1 ROSCONSOLE_STDOUT_LINE_BUFFERED=1 && \
      exec timeout -s INT -k 30 90 roslaunch -p $port e2dc train.launch task:=cartpole \
      overrides:=$TMP/run/small.yaml" > "$log" 2>&1 &
  pid=$!
  early=0
  for ((i = 0; i < 90; ++i)); do
    sleep 1
    if ! kill -0 "$pid" 2>/dev/null; then
      early=1
      break
    fi
    grep -Eq 'learner: [1-9][0-9]* updates' "$log" && break
  done
  kill -INT "$pid" 2>/dev/null
  wait "$pid"
  reap
  msg=""
  for want in "sim_node: task cartpole" "agent_node .*: variant" "learner_node: variant" \
              "learner: [1-9][0-9]* updates"; do
    grep -Eq "$want" "$log" || msg="${msg:+$msg; }no line '$want'"
  done
  grep -Eq "process has died|\[FATAL\]" "$log" && msg="${msg:+$msg; }a node died"
  [[ $early == 0 ]] || msg="${msg:+$msg; }roslaunch ended by itself"
  # The ROS home: the key and the checkpoint there, HOME untouched.
  key="$ROS_HOME_DIR/e2dc.key"
  [[ "$(stat -c %a "$key" 2>/dev/null)" == 600 ]] || msg="${msg:+$msg; }no key file $key, mode 600"
  folder="$ROS_HOME_DIR/e2dc/checkpoints"
  [[ "$(stat -c %a "$folder" 2>/dev/null)" == 700 ]] ||
    msg="${msg:+$msg; }no checkpoint folder $folder, mode 700"
  in_install "'$INSTALL/lib/e2dc/e2dc_checkpoint_info' --runs" >> "$log" 2>&1
  ckpt="$(in_install "'$INSTALL/lib/e2dc/e2dc_checkpoint_info' --runs --latest" 2>> "$log")"
  [[ "$ckpt" == "$folder"/cartpole-e2dc-seed0-*.ckpt && -f "$ckpt" ]] ||
    msg="${msg:+$msg; }no checkpoint of the run in $folder (e2dc_checkpoint_info: '$ckpt')"
  [[ ! -e "$TMP/home/.ros" ]] || msg="${msg:+$msg; }$TMP/home/.ros was created (HOME, not ROS_HOME)"
  ls -laR "$ROS_HOME_DIR" >> "$log" 2>&1
  record roslaunch "$msg" "$log" $t
else
  not_run roslaunch
fi

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/downstream.log"
if [[ $INSTALLED == 1 ]]; then
  mkdir -p "$TMP/dws/src"
  cp -r "$ROOT/test/downstream/e2dc_downstream_test" "$TMP/dws/src/"
  rm -f "$TMP/dws/src/CATKIN_IGNORE" "$TMP/dws/src/e2dc_downstream_test/CATKIN_IGNORE"
  msg=""
  in_install "cd '$TMP/dws' && timeout 600 catkin_make -DCMAKE_BUILD_TYPE=Release \
      -DPYTHON_EXECUTABLE=/usr/bin/python3 -j$JOBS && \
      devel/lib/e2dc_downstream_test/e2dc_downstream_test hopper" > "$log" 2>&1 ||
    msg="building or running e2dc_downstream_test failed"
  found="$(sed -n 's/^e2dc_DIR:PATH=//p' "$TMP/dws/build/CMakeCache.txt" 2>/dev/null)"
  [[ -n "$msg" || "$found" == "$INSTALL/share/e2dc/cmake" ]] ||
    msg="the downstream build found e2dc in '$found', not $INSTALL/share/e2dc/cmake"
  [[ -n "$msg" ]] || grep -qx "model_dir $INSTALL/share/e2dc/models" "$log" ||
    msg="the downstream binary did not read the models from $INSTALL/share/e2dc/models"
  [[ -n "$msg" ]] || grep -qx "ok" "$log" || msg="e2dc_downstream_test did not finish"
  record downstream "$msg" "$log" $t
else
  not_run downstream
fi

# ---------------------------------------------------------------------------------------------
t=$SECONDS
log="$TMP/downstream_task.log"
LIB="$TMP/dws/devel/lib/libe2dc_downstream_tasks.so"
DOWNSTREAM_RETURN=110
DOWNSTREAM_ARGS="--task_library '$LIB' --task double_integrator --hidden 16 --embed_dim 8 \
  --num_quantiles 8 --batch_size 16 --threads 1 --warmup_steps 500 --eval_every 1000 \
  --eval_episodes 10 --log_every 1000 --checkpoint '$TMP/run/double_integrator.ckpt'"
if [[ $INSTALLED == 1 && -f "$LIB" ]]; then
  msg=""
  in_install "'$INSTALL/lib/e2dc/e2dc_task_info' --task_library '$LIB' --task double_integrator \
      && timeout 300 '$INSTALL/lib/e2dc/e2dc_train' $DOWNSTREAM_ARGS --steps 6000 \
      && timeout 300 '$INSTALL/lib/e2dc/e2dc_train' $DOWNSTREAM_ARGS --steps 6500 --resume true" \
    > "$log" 2>&1 || msg="e2dc_task_info or e2dc_train on the library's task failed (exit status $?)"
  [[ -n "$msg" ]] || grep -qx "origin  *$(realpath "$LIB")" "$log" ||
    msg="e2dc_task_info does not name $LIB as the task's origin"
  final="$(sed -n 's/^final evaluation at [0-9]* steps: \([-0-9.]*\) .*/\1/p' "$log" | head -n 1)"
  [[ -n "$msg" || -n "$final" ]] || msg="e2dc_train printed no final evaluation"
  [[ -n "$msg" ]] || awk -v f="$final" -v w="$DOWNSTREAM_RETURN" 'BEGIN { exit !(f >= w) }' ||
    msg="the final evaluation return $final is below $DOWNSTREAM_RETURN: it did not learn"
  record downstream_task "$msg" "$log" $t
else
  record downstream_task "not run: no install space or no task library from the downstream check" \
    /dev/null $t
fi

# ---------------------------------------------------------------------------------------------
/usr/bin/python3 - "$RESULTS" "$OUT/install_space.xml" << 'EOF'
import glob, os, re, sys
import xml.etree.ElementTree as ET

results, path = sys.argv[1], sys.argv[2]
def text(p):
    with open(p, "rb") as f:
        s = f.read().decode("utf-8", errors="replace")
    s = re.sub(r"\x1b\[[0-9;]*[A-Za-z]", "", s)  # colours
    return re.sub(r"[\x00-\x08\x0b\x0c\x0e-\x1f]", "", s)
suite = ET.Element("testsuite", name="e2dc_install_space")
failures, total = 0, 0.0
for base in sorted(p[:-5] for p in glob.glob(os.path.join(results, "*.name"))):
    name, message, seconds = text(base + ".name"), text(base + ".message"), text(base + ".time")
    total += float(seconds)
    case = ET.SubElement(suite, "testcase", classname="install_space", name=name, time=seconds)
    if message:
        failures += 1
        tail = "\n".join(text(base + ".log").splitlines()[-60:])
        ET.SubElement(case, "failure", message=message, type="failure").text = tail
suite.set("tests", str(len(suite)))
suite.set("failures", str(failures))
suite.set("errors", "0")
suite.set("time", "%g" % total)
ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)
EOF
echo "install_space_test: $((N - FAILED)) of $N checks passed; results in $OUT/install_space.xml"
[[ $FAILED == 0 ]]
