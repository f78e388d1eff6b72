# The medium protocol: the paper's batch, update rules and budget at half its network width, for
# the Humanoid study (scripts/run_humanoid_study.sh, docs/results.md). Load it after the variant's
# and the task's files, which it overrides:
#   e2dc_train --config config/variants/e2dc.yaml --config config/tasks/humanoid.yaml \
#              --config config/presets/medium.yaml [--precision bfloat16]
# The variant keeps its own target atoms: e2dc M 8 x K 8, iqn M 64 x K 1 (the paper's values: both
# 64 target atoms per next state), and e2dc's UCB (L 12, lambda 50). Updates per step, learning
# rates, discount and target smoothing stay the variant's (the paper's).
hidden: 128             # policy and critic width (paper: 256)
embed_dim: 64           # cosine features of the tau embedding (paper: 64)
batch_size: 256         # transitions per update (paper: 256)
num_quantiles: 32       # N predicted fractions (paper: 64)
summary_quantiles: 32   # N of the UCB scores and the agent's summaries (paper: 64)
warmup_steps: 10000     # uniform-random steps before the first update (paper: 10,000)
steps: 200000           # environment steps (the paper's Table 1)
eval_every: 10000       # deterministic evaluation period in steps
eval_episodes: 10       # episodes per evaluation
replay_capacity: 1000000  # holds every transition of the run (paper: 1M)
threads: 2              # both cores of this machine kind
