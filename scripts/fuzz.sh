#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang++, ASan + UBSan) into build/.ws/fuzz-build and runs each
# for a bounded time, starting from a copy of its committed seed corpus (fuzz/corpus/<target>,
# never written to; what the fuzzer adds stays in build/.ws/fuzz-build/corpus/<target>).
#   scripts/fuzz.sh [seconds_per_target] [junit_dir]
# With junit_dir, writes junit_dir/fuzz.xml: one testcase per target, failed with the log's tail
# when the target did not build, crashed, leaked, ran out of memory or hung on an input (the input
# is kept under build/.ws/fuzz-build/artifacts/<target>/). Exit status 0 when every target ran clean.
# To rerun a failing input: build/.ws/fuzz-build/<target>_fuzzer <file>. The messages target needs the
# catkin workspace's generated headers (make build); E2DC_WS names another workspace than build/.ws.
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
junit=${2:-}
ws=${E2DC_WS:-$root/build/.ws}
build=$ws/fuzz-build
jobs=${JOBS:-2}
targets=(
  checkpoint weights flat_yaml messages
)

if ! [[ $seconds =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "usage: scripts/fuzz.sh [seconds_per_target] [junit_dir] (got seconds '$seconds')" >&2
  exit 2
fi
mkdir -p "$build/logs"
[ -z "$junit" ] || mkdir -p "$junit"

declare -A verdict detail took
failed=0

config_log=$build/logs/configure.log
configured=1
if ! clang++ --version >"$config_log" 2>&1; then
  echo "clang++ is missing: the fuzzers need clang (make deps)" >>"$config_log"
  configured=0
elif ! cmake -S "$root/fuzz" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DE2DC_WS="$ws" \
  >>"$config_log" 2>&1; then
  configured=0
fi

for t in "${targets[@]}"; do
  start=$SECONDS
  why=""
  log=$build/logs/$t.log
  corpus=$build/corpus/$t
  artifacts=$build/artifacts/$t
  if [ "$configured" -eq 0 ]; then
    why="the fuzz build did not configure"
    log=$config_log
  elif [ "$t" = messages ] && [ ! -f "$ws/devel/include/e2dc/SetWeights.h" ]; then
    why="no generated message headers in $ws/devel/include (run make build first)"
    echo "$why" >"$log"
  elif ! cmake --build "$build" --target "${t}_fuzzer" --parallel "$jobs" \
    >"$build/logs/$t.build.log" 2>&1; then
    why="${t}_fuzzer did not build"
    log=$build/logs/$t.build.log
  else
    mkdir -p "$corpus" "$artifacts"
    cp -R "$root/fuzz/corpus/$t/." "$corpus/"
    seeds=()
    [ "$t" != flat_yaml ] || seeds=("$root/config")  # the real configuration files, read only
    # libFuzzer writes new inputs to the first corpus directory only. The outer timeout is a
    # backstop for a run that does not stop by itself.
    let limit=seconds+120
    timeout -k 10 "$limit" "$build/${t}_fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 \
      -timeout=30 -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" "${seeds[@]}" \
      >"$log" 2>&1
    rc=$?
    [ "$rc" -eq 0 ] || why="${t}_fuzzer exited with status $rc; the input is in $artifacts"
  fi
  let "took[$t]=SECONDS-start"
  if [ -n "$why" ]; then
    verdict[$t]=$why
    detail[$t]=$(tail -n 60 "$log" 2>/dev/null)
    let failed+=1
    echo "fuzz: $t: FAILED: $why (log: $log)"
  else
    verdict[$t]=ok
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    echo "fuzz: $t: ok (${took[$t]} s, ${runs:-?} inputs)"
  fi
done

if [ -n "$junit" ]; then
  out=$junit/fuzz.xml
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo "<testsuite name=\"fuzz\" tests=\"${#targets[@]}\" failures=\"$failed\" errors=\"0\">"
    for t in "${targets[@]}"; do
      echo -n "  <testcase classname=\"fuzz\" name=\"$t\" time=\"${took[$t]}\""
      if [ "${verdict[$t]}" = ok ]; then
        echo "/>"
      else
        echo ">"
        # printable ASCII, tabs and newlines only, markup characters escaped
        message=$(printf '%s' "${verdict[$t]}" | tr -cd '\40-\176' | sed -e 's/&/\&amp;/g' \
          -e 's/</\&lt;/g' -e 's/>/\&gt;/g' -e 's/"/\&quot;/g')
        echo "    <failure message=\"$message\">"
        printf '%s\n' "${detail[$t]}" | tr -cd '\11\12\15\40-\176' | sed -e 's/&/\&amp;/g' \
          -e 's/</\&lt;/g' -e 's/>/\&gt;/g'
        echo "    </failure>"
        echo "  </testcase>"
      fi
    done
    echo "</testsuite>"
  } >"$out"
  echo "fuzz: results in $out"
fi
[ "$failed" -eq 0 ]
