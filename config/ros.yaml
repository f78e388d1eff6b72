# Settings of the ROS stack only (the trainer never reads this file): loaded as private parameters
# of every node by launch/train.launch, after the variant's and the task's files.
# learner_node
push_every: 200           # push the weights to every agent's set_weights every this many updates
checkpoint_every_updates: 0  # write the checkpoint every this many updates (0: not by count)
checkpoint_period: 60     # ... and after this many seconds of training (0: not by time); always at shutdown
checkpoint_first: 10      # the first save of a learner process this soon (0: after a full period)
checkpoint_keep: 3        # checkpoint auto: the newest this many runs of a task/variant/seed are kept
utd_slack: 10             # transitions the agents may run ahead of the update-to-data ratio
stats_period: 1.0         # seconds between e2dc/LearnerStats messages on /learner/stats
# agent_node
throttle: true            # hold actions while the learner is behind its update-to-data ratio
actor_threads: 1          # threads of the actor's forward passes
# sim_node and cartpole_sim.py
resend_period: 1.0        # s: a lockstep simulator repeats its observation while no action came
tf_period: 0.02           # s: least time between two tf transforms of the bodies
scene_markers: true       # every body on tf and a latched marker per visual shape (RViz)
ray_markers: false        # the walkers' lidar rays as a marker on scene_rays
