# Cart-pole (Gym InvertedPendulum-v4): obs 4, act 1, reward 1 per step, 1000 steps. Not in the paper; a quick check.
# Flat key: value settings read by the trainer (e2dc_train --config) and loaded as private
# parameters of sim_node, agent_node and learner_node by launch/train.launch (after the variant's
# file, so a task may override a variant key).
task: cartpole          # core task name (sim/task.h); the simulator's MJCF is models/<task>.xml
steps: 20000            # environment steps of a trainer run (the paper reports 200K and trains to 5M)
warmup_steps: 1000      # uniform-random actions before the first update (per agent in ROS)
updates_per_step: 1       # gradient steps per environment step after warm-up (the update-to-data ratio)
replay_capacity: 1000000  # transitions the replay buffer holds (uniform, with replacement)
eval_every: 2000        # trainer: deterministic evaluation period in steps
eval_episodes: 10         # trainer: episodes per evaluation (average undiscounted return)
# Small networks: the cart-pole is a quick check, and at the paper's sizes (which the MuJoCo tasks
# keep) an update takes 0.2-0.35 s. With these, `make run` and the trainer solve it in about 10K
# steps. These keys override the variant's file; M, K and the critic kind stay the variant's.
hidden: 32              # width of the policy and critic layers (paper: 256)
embed_dim: 16           # cosine features of the tau embedding (paper: 64)
batch_size: 64          # transitions per update (paper: 256)
num_quantiles: 8        # N predicted fractions (paper: 64)
summary_quantiles: 16   # N of the agent's per-candidate summaries
ucb_lambda: 1           # returns here are O(100); the paper's 50 suits returns of O(1000s)
