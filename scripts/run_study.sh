#!/bin/bash
# The protocol of docs/study (what `make study` runs): Hopper, HalfCheetah and Walker2d; sac, iqn
# and e2dc; seeds 0 and 1; 30K environment steps each; plus e2dc with UCB at sampled fractions on
# Hopper. Smaller than the paper so that it fits about 90 minutes on 2 cores: hidden 64 (paper 256),
# batch 128 (256), N 16 (64), embed_dim 32 (64), iqn M 32 x K 1 and e2dc M 8 x K 4 (the same 32
# target atoms; paper 64 x 1 and 8 x 8), 5K warm-up steps (10K). Everything else is the variant's
# YAML (UCB L 12, lambda 50). Two runs at a time, each resumable; call again to finish a cut-off
# study. Extra arguments go to scripts/study.py (e.g. --report-only, --jobs 1).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exec /usr/bin/python3 "$ROOT/scripts/study.py" --out "${STUDY_OUT:-$ROOT/docs/study}" \
  --tasks hopper,halfcheetah,walker2d --variants sac,iqn,e2dc --seeds 0,1 --steps 30000 \
  --set warmup_steps=5000,eval_every=2500,eval_episodes=5,hidden=64,batch_size=128 \
  --set replay_capacity=50000,checkpoint_every_updates=10000,threads=1 \
  --set-for iqn+e2dc:embed_dim=32,num_quantiles=16,summary_quantiles=16 \
  --set-for iqn:target_quantiles=32 \
  --set-for e2dc:target_quantiles=8,target_actions=4 \
  --extra sampled:e2dc:hopper:ucb_fractions=sampled \
  --jobs 2 "$@"
