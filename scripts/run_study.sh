#!/bin/bash
# The protocol of docs/results.md (what `make study` runs). Hopper, Walker2d and HalfCheetah; sac,
# iqn and e2dc at the study's small networks (config/presets/quick.yaml: hidden 64, batch 128, N 16,
# embed_dim 32, 5K warm-up steps) plus sac at its reference width 256; on Hopper also the paper's
# ablations iqn_mtv (multi-sample targets alone) and iqn_ucb (UCB alone), and e2dc in bfloat16
# beside its float arm. Seeds 0-4, 25K environment steps per run, evaluations of 10 episodes every
# 2,500 steps. Target atoms: iqn and iqn_ucb M 32 x K 1, e2dc and iqn_mtv M 8 x K 4 (32 each; the
# paper has 64). About 75 runs, two at a time (threads 1 each). Runs live in $STUDY_WORK (default
# .study/), resumable; the report (tables with intervals, figures, per-run CSVs) goes to
# $STUDY_OUT (default docs/study/). Extra arguments go to scripts/study.py (e.g. --report-only).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tasks="hopper,walker2d,halfcheetah"
extras=()
for t in ${tasks//,/ }; do extras+=(--extra "w256:sac:$t:hidden=256"); done
extras+=(--extra ":iqn_mtv:hopper:" --extra ":iqn_ucb:hopper:")
extras+=(--extra "bf16:e2dc:hopper:precision=bfloat16")
exec /usr/bin/python3 "$ROOT/scripts/study.py" --out "${STUDY_OUT:-$ROOT/docs/study}" \
  --work "${STUDY_WORK:-$ROOT/.study}" \
  --tasks "$tasks" --variants sac,iqn,e2dc --seeds 0,1,2,3,4 \
  --preset "$ROOT/config/presets/quick.yaml" --steps 25000 \
  --set eval_every=2500,eval_episodes=10,replay_capacity=50000,checkpoint_every_updates=5000 \
  --set threads=1 \
  --set-for iqn+iqn_ucb:target_quantiles=32,target_actions=1 \
  --set-for e2dc+iqn_mtv:target_quantiles=8,target_actions=4 \
  "${extras[@]}" \
  --compare e2dc:iqn,e2dc:sac,e2dc:sac-w256,iqn:sac,sac-w256:sac \
  --compare e2dc:iqn_mtv,e2dc:iqn_ucb,iqn_mtv:iqn,iqn_ucb:iqn,e2dc-bf16:e2dc \
  --reference hopper=1834,walker2d=557,halfcheetah=5547 \
  --reference-name "SAC at 200K steps, the paper's Table 1" --panel-reference e2dc,iqn \
  --w1-task hopper --w1-starts 10 --rollouts 50 --jobs 2 "$@"
