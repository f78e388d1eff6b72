#!/bin/bash
# The paper's Table 1 protocol at its own settings (config/presets/paper.yaml): the seven MuJoCo
# tasks, sac, iqn and e2dc, seeds 0-4 (the paper has 10 for Humanoid), 200K environment steps per
# run, evaluated every 5K steps with 10 episodes. 105 runs; at the time per 1K steps that
# docs/training.md gives for this 2-core machine kind this is weeks here, so it is meant for a
# machine with many cores: each run takes THREADS threads (default 2) and JOBS runs go at once
# (default: the cores / THREADS). Resumable like `make study`; runs in $STUDY_WORK (default
# .study-paper/), the report in $STUDY_OUT (default .study-paper/report/). Extra arguments go to
# scripts/study.py (e.g. --tasks hopper --seeds 0, or --set precision=bfloat16).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
threads="${THREADS:-2}"
jobs="${JOBS:-$(( $(nproc) / threads > 0 ? $(nproc) / threads : 1 ))}"
work="${STUDY_WORK:-$ROOT/.study-paper}"
exec /usr/bin/python3 "$ROOT/scripts/study.py" --out "${STUDY_OUT:-$work/report}" --work "$work" \
  --tasks halfcheetah,walker2d,hopper,ant,swimmer,humanoid,humanoidstandup \
  --variants sac,iqn,e2dc --seeds 0,1,2,3,4 \
  --preset "$ROOT/config/presets/paper.yaml" --set "threads=$threads" \
  --compare e2dc:iqn,e2dc:sac,iqn:sac \
  --reference halfcheetah=5547,walker2d=557,hopper=1834,ant=1552,swimmer=41.4,humanoid=862,humanoidstandup=149000 \
  --reference-name "SAC at 200K steps, the paper's Table 1" \
  --w1-task humanoid --w1-starts 10 --rollouts 100 --jobs "$jobs" "$@"
