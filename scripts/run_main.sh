#!/bin/bash
# What `make run` runs: the ROS stack (launch/train.launch) on the cart-pole by default, showing the
# learner's progress, until Ctrl-C or for a duration. Arguments go to roslaunch, e.g.
#   make run RUN_ARGS="task:=hopper variant:=iqn actors:=2 duration:=600"
#   bash scripts/run_main.sh checkpoint:=/tmp/cartpole.ckpt
#   make run RUN_ARGS="resume:=latest"     # continues the newest cart-pole run
# duration:=SECONDS (this script's own) stops the stack cleanly (SIGINT, final checkpoint) after that
# long. Without the ROS nodes built it falls back to the single-process trainer (e2dc_train).
# The learner checkpoints by default (train.launch's checkpoint:=auto: a new file per run under
# $ROS_HOME/e2dc/checkpoints, else ~/.ros/...); when the stack stops, this script names the file
# and how to continue it.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="${E2DC_WS:-$ROOT/build/.ws}"

if [[ ! -f "$WS/devel/setup.bash" ]]; then
  echo "run_main.sh: no catkin workspace at $WS (run 'make build' first)" >&2
  exit 1
fi
# shellcheck disable=SC1091
source "$WS/devel/setup.bash"

# Loopback unless the user asks for a network: the master and every node advertise 127.0.0.1
# (docs/security.md). Set ROS_MASTER_URI / ROS_IP yourself to use a network.
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://127.0.0.1:11311}"
[[ -n "${ROS_IP:-}${ROS_HOSTNAME:-}" ]] || export ROS_IP=127.0.0.1

duration=""
args=()
for a in "$@"; do
  case "$a" in
    duration:=*) duration="${a#duration:=}" ;;
    *) args+=("$a") ;;
  esac
done

if [[ ! -x "$WS/devel/lib/e2dc/learner_node" ]]; then
  echo "run_main.sh: the ROS nodes are not built; running the single-process trainer instead"
  exec "$WS/devel/lib/e2dc/e2dc_train" "${args[@]}"
fi

has_task=0
task=cartpole variant=e2dc seed=0 checkpoint=auto
for a in "${args[@]}"; do
  case "$a" in
    task:=*) has_task=1 task="${a#task:=}" ;;
    variant:=*) variant="${a#variant:=}" ;;
    seed:=*) seed="${a#seed:=}" ;;
    checkpoint:=*) checkpoint="${a#checkpoint:=}" ;;
  esac
done
[[ $has_task == 1 ]] || args=(task:=cartpole "${args[@]}")

# Where this run's checkpoint is and how to continue it, once the stack has stopped.
where() {
  local path="$checkpoint" again="resume:=true checkpoint:=$checkpoint"
  if [[ "$checkpoint" == auto ]]; then
    path="$("$WS/devel/lib/e2dc/e2dc_checkpoint_info" --runs --latest --task "$task" \
      --variant "$variant" --seed "$seed" 2> /dev/null)" || path=""
    again="task:=$task variant:=$variant seed:=$seed resume:=latest"
  fi
  if [[ -z "$checkpoint" ]]; then
    echo "run_main.sh: no checkpoint was written (checkpoint:='')"
  elif [[ -n "$path" && -f "$path" ]]; then
    echo "run_main.sh: the learner's checkpoint: $path"
    echo "run_main.sh: continue it with: make run RUN_ARGS=\"$again\""
  else
    echo "run_main.sh: the learner wrote no checkpoint (it stopped before its first save)"
  fi
}

echo "run_main.sh: roslaunch e2dc train.launch ${args[*]}${duration:+ (for ${duration} s)}"
echo "run_main.sh: the learner prints a progress line every log_period (5 s); Ctrl-C stops it."
echo "run_main.sh: inspect with: rostopic echo /learner/stats, rostopic echo /actor_0/quantiles"
if [[ "$checkpoint" == auto ]]; then
  echo "run_main.sh: the learner checkpoints to a new file for this run in" \
    "\$ROS_HOME/e2dc/checkpoints (else ~/.ros/e2dc/checkpoints; its log names the file and the" \
    "save period); a learner that dies is started again and resumes it"
fi
# Ctrl-C reaches roslaunch (which stops its nodes, the learner writing its final checkpoint) and
# this shell, which then goes on to say where the checkpoint is.
trap 'true' INT
# roslaunch with the bind shim, as the workspace's roslaunch function runs it (timeout bypasses
# shell functions): the master, roslaunch's server and rosout listen on ROS_IP only.
shim="$WS/devel/lib/e2dc/libe2dc_bind_to_ros_ip.so"
if [[ -n "$duration" ]]; then
  timeout -s INT -k 30 "$duration" env LD_PRELOAD="$shim${LD_PRELOAD:+ $LD_PRELOAD}" \
    roslaunch e2dc train.launch "${args[@]}" || rc=$?
  [[ ${rc:-0} == 124 ]] && rc=0
else
  roslaunch e2dc train.launch "${args[@]}" || rc=$?
fi
where
exit "${rc:-0}"
