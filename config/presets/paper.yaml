# The paper's settings (Table 1 protocol: 200K environment steps, evaluated every 5K with 10
# episodes). Load it after the variant's and the task's files:
#   e2dc_train --config config/variants/e2dc.yaml --config config/tasks/hopper.yaml \
#              --config config/presets/paper.yaml [--precision bfloat16]
# Time per 1K steps on this machine kind: docs/training.md. The variant keeps its own M x K
# (e2dc 8 x 8, iqn 64 x 1) and UCB settings (L 12, lambda 50).
hidden: 256
embed_dim: 64
batch_size: 256
num_quantiles: 64
summary_quantiles: 64
warmup_steps: 10000
steps: 200000
eval_every: 5000
eval_episodes: 10
replay_capacity: 1000000
threads: auto
