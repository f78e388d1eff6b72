# The settings of scripts/point_mass_sim.py's task, as a user of sim:=external gives them with
# task_config:= (no config/tasks file loads for an external simulator by default): small networks,
# a short warm-up, and a UCB bonus for returns of O(10-100).
hidden: 32
embed_dim: 16
batch_size: 32
num_quantiles: 8
summary_quantiles: 8
target_quantiles: 4
target_actions: 4
ucb_candidates: 4
ucb_lambda: 1           # the variant's 50 suits returns of O(1000s)
warmup_steps: 300       # about three random episodes before the policy acts
threads: 1              # tiny products gain nothing from a second thread; the agents need the other core
