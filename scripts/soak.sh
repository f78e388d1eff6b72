#!/bin/bash
# What `make soak` runs: the chaos soak of test/ros/chaos.test for SECONDS (default 1800) of
# random faults instead of `make test`'s bounded schedule (seeded; the same checks after every
# fault), then its report: the faults injected and survived, what each learner restart cost
# (updates since the last save, transitions lost) and how long recovery took, and the run's end.
#   bash scripts/soak.sh [SECONDS] [SEED]     (make soak SOAK_SECONDS=600 SOAK_SEED=3)
# The report is also kept in <workspace>/build/test_results/e2dc/soak_report.txt.
set -o pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="${E2DC_WS:-$ROOT/build/.ws}"
SECONDS_OF_FAULTS="${1:-1800}"
SEED="${2:-21}"
if ! [[ "$SECONDS_OF_FAULTS" =~ ^[0-9]+$ && "$SECONDS_OF_FAULTS" -gt 0 && "$SEED" =~ ^[0-9]+$ ]]
then
  echo "soak.sh: SECONDS and SEED must be whole numbers (SECONDS > 0)," \
    "not '$SECONDS_OF_FAULTS' '$SEED'" >&2
  exit 2
fi
if [[ ! -f "$WS/devel/setup.bash" ]]; then
  echo "soak.sh: no catkin workspace at $WS (run 'make build' first)" >&2
  exit 1
fi
# shellcheck disable=SC1091
source "$WS/devel/setup.bash"
OUT="$WS/build/test_results/e2dc"
mkdir -p "$OUT"
REPORT="$OUT/soak_report.txt"
rm -f "$REPORT"
echo "soak.sh: the chaos soak for $SECONDS_OF_FAULTS s (seed $SEED); the report follows at the end"
# The test's own limit: the faults, then reaching the solve threshold and a last save.
rostest --text e2dc chaos.test duration:="$SECONDS_OF_FAULTS" seed:="$SEED" \
  time_limit:="$((SECONDS_OF_FAULTS + 900))" report:="$REPORT"
rc=$?
echo
if [[ -s "$REPORT" ]]; then
  cat "$REPORT"
else
  echo "soak.sh: no report (the soak failed before its end; rostest's output above says why)"
fi
exit $rc
