# BipedalWalker (Gymnasium BipedalWalker-v3, Box2D): obs 24, act 4, terminates on a fall (-100) or
# at the far end, truncated at 1600 steps. Not in the paper's Table 1, whose Biped Walker (H) is
# config/tasks/bipedal_walker_hardcore.yaml.
# Flat key: value settings read by the trainer (e2dc_train --config) and loaded as private
# parameters of sim_node, agent_node and learner_node by launch/train.launch (after the variant's
# file, so a task may override a variant key).
task: bipedal_walker  # core task name (sim/task.h); a Box2D task: it reads no model file
steps: 200000           # environment steps of a trainer run (the paper reports 200K and trains to 5M)
warmup_steps: 10000     # uniform-random actions before the first update (per agent in ROS)
updates_per_step: 1       # gradient steps per environment step after warm-up (the update-to-data ratio)
replay_capacity: 1000000  # transitions the replay buffer holds (uniform, with replacement)
eval_every: 5000        # trainer: deterministic evaluation period in steps
eval_episodes: 10         # trainer: episodes per evaluation (average undiscounted return)
