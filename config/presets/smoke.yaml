# A smoke run (about 20 s on one core): e2dc, or the variant loaded before this file, on the
# cart-pole with small networks, stopping once its evaluation reaches 950 of 1000 (about 10K steps).
#   e2dc_train --config config/presets/smoke.yaml
task: cartpole
steps: 20000
warmup_steps: 1000
eval_every: 1000
eval_episodes: 5
stop_return: 950
hidden: 32
embed_dim: 16
batch_size: 64
num_quantiles: 8
summary_quantiles: 16
ucb_lambda: 1
threads: 1
