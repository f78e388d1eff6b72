# Small networks and short warm-ups so the rostests run in seconds on two cores.
hidden: 32
embed_dim: 16
batch_size: 32
num_quantiles: 8
summary_quantiles: 8
target_quantiles: 4
target_actions: 4
ucb_candidates: 4
warmup_steps: 200
push_every: 50
stats_period: 0.25
resend_period: 0.5
threads: 1              # tiny products gain nothing from a second thread; the agents need the other core
