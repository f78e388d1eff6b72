#!/bin/bash
# The Humanoid study of docs/results.md (`make study-humanoid`): iqn and e2dc at the medium preset
# (config/presets/medium.yaml: hidden 128, batch 256, N 32, embed 64, 10K warm-up steps; e2dc
# M 8 x K 8 with UCB, iqn M 64 x K 1) and sac at its reference width 256 (sac-w256), seeds 0-4,
# 200K environment steps, evaluations of 10 episodes every 10K steps, bfloat16 products for every
# arm, 2 threads, one run at a time at nice 19, every arm of a seed before the next seed; then W1
# of the final critics over 10 start states (50 rollouts each).
#
# Pinned: the runs use the binary and the configs of commit STUDY_COMMIT (default below), cloned
# and built once in a tree of their own, STUDY_HOME/source, so that work on this checkout never
# changes a run. STUDY_HOME defaults to e2dc-studies/humanoid-COMMIT beside this checkout, where a
# new clone does not wipe it. Runs checkpoint every 10,000 updates; started again, the study skips
# finished runs and resumes a cut-off one from its checkpoint (bit for bit). Each finished run's
# CSV and marker are committed to this checkout as it finishes (docs/study-humanoid/runs/); the
# report goes to docs/study-humanoid/. Stop it with `kill` (the cut-off run loses at most one
# checkpoint period). Extra arguments go to scripts/study.py (e.g. --report-only). With
# STUDY_SOURCE=DIR the configs come from DIR and the binary from --train, and nothing is cloned
# or built (the unit tests resolve the protocol that way).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
pinned="${STUDY_COMMIT:-a68f711}"
home="${STUDY_HOME:-$(dirname "$ROOT")/e2dc-studies/humanoid-$pinned}"
out="${STUDY_OUT:-$ROOT/docs/study-humanoid}"
tools=()
if [ -n "${STUDY_SOURCE:-}" ]; then
  src="$STUDY_SOURCE"
else
  src="$home/source"
  want="$(git -C "$ROOT" rev-parse --verify "$pinned^{commit}")" ||
    { echo "run_humanoid_study: commit $pinned is not in $ROOT" >&2; exit 2; }
  if [ ! -e "$src/.git" ]; then
    mkdir -p "$home"
    git clone -q --no-checkout "$ROOT" "$src"
    git -C "$src" checkout -q --detach "$want"
  fi
  have="$(git -C "$src" rev-parse HEAD)"
  [ "$have" = "$want" ] ||
    { echo "run_humanoid_study: $src is at $have, not the pinned $want" >&2; exit 2; }
  [ -z "$(git -C "$src" status --porcelain)" ] ||
    { echo "run_humanoid_study: $src has changes; the pinned tree must stay clean" >&2; exit 2; }
  bin="$src/build/.ws/devel/lib/e2dc"
  if [ ! -x "$bin/e2dc_train" ] || [ ! -x "$bin/e2dc_dist_match" ] || [ ! -x "$bin/e2dc_task_info" ]; then
    make -C "$src" -s "$src/build/.ws/src/e2dc"
    (cd "$src/build/.ws" && nice -n 19 catkin_make -DCMAKE_BUILD_TYPE=Release \
      -DPYTHON_EXECUTABLE=/usr/bin/python3 -j2 e2dc_train e2dc_dist_match e2dc_task_info)
  fi
  tools=(--train "$bin/e2dc_train" --dist-match "$bin/e2dc_dist_match")
fi
mkdir -p "$home/work"
exec nice -n 19 /usr/bin/python3 "$ROOT/scripts/study.py" --out "$out" --work "$home/work" \
  --source "$src" "${tools[@]}" \
  --tasks humanoid --variants iqn,e2dc --seeds 0,1,2,3,4 --order seed \
  --preset "$src/config/presets/medium.yaml" \
  --set precision=bfloat16,threads=2,checkpoint_every_updates=10000 \
  --extra "w256:sac:humanoid:hidden=256" \
  --compare e2dc:iqn,e2dc:sac-w256,iqn:sac-w256 \
  --w1-task humanoid --w1-starts 10 --rollouts 50 --jobs 1 --commit-runs "$@"
