# The quick MuJoCo protocol: the study's small networks and budget (docs/results.md), about 2.5 min
# per run on one core. Load it after the variant's and the task's files, which it overrides:
#   e2dc_train --config config/variants/e2dc.yaml --config config/tasks/hopper.yaml \
#              --config config/presets/quick.yaml
# The study also halves the target atoms (M x K = 32, scripts/run_study.sh); this file keeps the
# variant's (64).
hidden: 64              # policy and critic width (paper: 256)
embed_dim: 32           # cosine features of the tau embedding (paper: 64)
batch_size: 128         # transitions per update (paper: 256)
num_quantiles: 16       # N predicted fractions (paper: 64)
summary_quantiles: 16   # N of the UCB scores and the agent's summaries (paper: 64)
warmup_steps: 5000      # uniform-random steps before the first update (paper: 10,000)
steps: 25000            # environment steps (paper's Table 1: 200,000)
eval_every: 2500        # deterministic evaluation period in steps
eval_episodes: 10       # episodes per evaluation
replay_capacity: 50000  # holds every transition of the run
threads: 1              # the products at these sizes gain little from a second thread
