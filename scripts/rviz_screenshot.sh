#!/bin/bash
# A screenshot of RViz showing a policy, as docs/pictures/rviz_*.png were made: eval.launch with
# rviz:=true on a virtual display (Xvfb), its own ROS master, one picture after SECONDS seconds.
#   scripts/rviz_screenshot.sh CHECKPOINT TASK OUT.png [SECONDS] [eval.launch arguments...]
# e.g. scripts/rviz_screenshot.sh ~/.ros/e2dc/checkpoints/hopper-e2dc-seed0-X.ckpt hopper shot.png
# Run from a built workspace (make build). SECONDS defaults to 20; mode:=realtime is passed, so
# the robot moves at its own pace.
set -euo pipefail
[ $# -ge 3 ] || { sed -n '2,7p' "$0" >&2; exit 2; }
ckpt="$1" task="$2" out="$3" wait="${4:-20}"
shift $(($# >= 4 ? 4 : 3))
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[ -f "$ckpt" ] || { echo "rviz_screenshot: no checkpoint $ckpt" >&2; exit 2; }
set +u  # the workspace's setup scripts read unset variables
# shellcheck disable=SC1091
source "$ROOT/build/.ws/devel/setup.bash"
set -u
tmp="$(mktemp -d)"
exec 3> >(cat > "$tmp/display")
Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp > "$tmp/xvfb.log" 2>&1 &
xvfb=$!
exec 3>&-
for _ in $(seq 100); do [ -s "$tmp/display" ] && break; sleep 0.1; done
display=":$(cat "$tmp/display")"
port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOME="$tmp/ros"
DISPLAY="$display" setsid roslaunch -p "$port" e2dc eval.launch checkpoint:="$ckpt" task:="$task" \
  mode:=realtime rviz:=true output:=log "$@" > "$tmp/launch.log" 2>&1 &
launch=$!
cleanup() {
  kill -INT -- "-$launch" 2> /dev/null || true
  wait "$launch" 2> /dev/null || true
  kill "$xvfb" 2> /dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
sleep "$wait"
import -display "$display" -window root "$out"
echo "rviz_screenshot: $out (after $wait s; launch log: $(grep -c . "$tmp/launch.log") lines)"
