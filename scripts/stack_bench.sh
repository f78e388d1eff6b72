#!/bin/bash
# Stack benchmark (run by `make bench`): train.launch at the paper's settings (e2dc, halfcheetah,
# one actor, lockstep) on a private ROS master; after the warm-up and a few settling updates, the
# learner's updates/s over a fixed number of updates, against the core benchmark's
# (BM_LearnerUpdate, halfcheetah dims) at the same threads and precision.
#   bash scripts/stack_bench.sh [threads (auto)] [precision (float)] [updates (20)]
# The core benchmark has 1 and 2 threads and every core (auto).
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="${E2DC_WS:-$ROOT/build/.ws}"
threads="${1:-auto}"
precision="${2:-float}"
updates="${3:-20}"
settle=3
[[ "$threads" == auto ]] && threads="$(nproc)"
if [[ "$precision" == float ]]; then
  p=0
elif [[ "$precision" == bfloat16 ]]; then
  p=1
else
  echo "stack_bench: precision is float or bfloat16, not $precision" >&2
  exit 2
fi
if [[ ! -x "$WS/devel/lib/e2dc/learner_node" ]]; then
  echo "stack_bench: the ROS nodes are not built (make build)" >&2
  exit 1
fi
# shellcheck disable=SC1091
source "$WS/devel/setup.bash"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/overrides.yaml" <<YAML
threads: $threads
precision: $precision
log_period: 1.0
YAML
# A master of its own on a free port, so that other stacks on this machine are not disturbed.
port="$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://localhost:$port" ROS_HOME="$tmp/ros"
log="$tmp/stack.log"
# In a process group of its own (job control on), so that the SIGINT below reaches roslaunch
# itself: $! may name a subshell that bash keeps between this script and roslaunch.
set -m
roslaunch -p "$port" e2dc train.launch task:=halfcheetah variant:=e2dc \
  overrides:="$tmp/overrides.yaml" output:=screen >"$log" 2>&1 &
launch=$!
set +m
# Progress lines "[ INFO] [<wall time>]: learner: <updates> updates (...)": the rate between the
# first with at least $settle updates and the first with $updates more, at their own stamps.
pattern='s/.*\[\([0-9.]*\)\]: learner: \([0-9]*\) updates.*/\1 \2/p'
measure='!t0 && $2 >= s { t0 = $1; u0 = $2 } t0 && $2 >= u0 + n { printf "%.3f", ($2 - u0) / ($1 - t0); exit }'
rate=""
for _ in $(seq 900); do
  kill -0 "$launch" 2>/dev/null || break
  sleep 1
  rate="$(sed -n "$pattern" "$log" | awk -v s="$settle" -v n="$updates" "$measure")"
  [[ -n "$rate" ]] && break
done
kill -INT -- "-$launch" 2>/dev/null || true
wait "$launch" 2>/dev/null || true
if [[ -z "$rate" ]]; then
  echo "stack_bench: no rate measured; the end of the launch log:" >&2
  tail -20 "$log" >&2
  exit 1
fi
# The core's rate, same threads and precision, from e2dc_bench's summary line. Progress lines
# arrive every second, so the stack's figure is good to about 1 s over the measured span.
core="$("$WS/devel/lib/e2dc/e2dc_bench" --benchmark_filter="BM_LearnerUpdate/0/$threads/$p/" 2>/dev/null |
  sed -n "s/^update halfcheetah *$threads thread(s) $precision *: *\([0-9.]*\) updates\/s.*/\1/p" | tail -1)"
report='BEGIN { printf "stack (train.launch, halfcheetah, e2dc, %d thread(s), %s): %.2f updates/s over %d updates; core benchmark %.2f updates/s; %.0f%%\n", t, p, s, n, c, (c > 0 ? 100 * s / c : 0) }'
awk -v s="$rate" -v c="$core" -v t="$threads" -v p="$precision" -v n="$updates" "$report"
