#!/usr/bin/env bash
# Runs a command with a busy loop beside it that keeps one of the machine's cores busy at normal
# priority, so that tests bound to timing fail here rather than by chance in CI. The loop is a
# plain shell loop (nothing to install); it ends with the command, also when the command fails or
# is interrupted. Exit status: the command's.
#   scripts/with_cpu_hog.sh make test
#   HOGS=2 scripts/with_cpu_hog.sh rostest e2dc stack.test
set -uo pipefail
[ $# -gt 0 ] || { echo "usage: $0 COMMAND [ARGS...]" >&2; exit 2; }
hogs=${HOGS:-1}
pids=()
stop() {
  [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null
  wait "${pids[@]}" 2>/dev/null
  pids=()
}
trap stop EXIT
trap 'stop; exit 130' INT TERM
for _ in $(seq "$hogs"); do
  sh -c 'while :; do :; done' &
  pids+=($!)
done
echo "with_cpu_hog: ${#pids[@]} busy loop(s) beside: $* (pids ${pids[*]})"
"$@"
rc=$?
stop
echo "with_cpu_hog: the command exited with $rc"
exit $rc
