#!/bin/bash
# What `make run` runs: the ROS stack (launch/train.launch) on the cart-pole by default, showing the
# learner's progress, until Ctrl-C or for a duration. Arguments go to roslaunch, e.g.
#   make run RUN_ARGS="task:=hopper variant:=iqn actors:=2 duration:=600"
#   bash scripts/run_main.sh checkpoint:=/tmp/cartpole.ckpt
# duration:=SECONDS (this script's own) stops the stack cleanly (SIGINT, final checkpoint) after that
# long. Without the ROS nodes built it falls back to the single-process trainer (e2dc_train).
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="${E2DC_WS:-$ROOT/.ws}"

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
for a in "${args[@]}"; do [[ "$a" == task:=* ]] && has_task=1; done
[[ $has_task == 1 ]] || args=(task:=cartpole "${args[@]}")

echo "run_main.sh: roslaunch e2dc train.launch ${args[*]}${duration:+ (for ${duration} s)}"
echo "run_main.sh: the learner prints a progress line every log_period (5 s); Ctrl-C stops it."
echo "run_main.sh: inspect with: rostopic echo /learner/stats, rostopic echo /actor_0/quantiles"
if [[ -n "$duration" ]]; then
  # roslaunch shuts its nodes down on SIGINT, the learner writing its final checkpoint.
  timeout -s INT -k 30 "$duration" roslaunch e2dc train.launch "${args[@]}" || rc=$?
  [[ ${rc:-0} == 124 ]] && rc=0
  exit "${rc:-0}"
fi
exec roslaunch e2dc train.launch "${args[@]}"
