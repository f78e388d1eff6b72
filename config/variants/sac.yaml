# SAC: two scalar Q-networks with an MSE loss, one next action from the online policy, one sample.
# Flat key: value settings read by the trainer (e2dc_train --config) and loaded as private
# parameters of agent_node and learner_node by launch/train.launch. Keys: docs/parameters.md.
variant: sac  # applied first: sets the critic kind, M, K, target_policy and selection below
# Networks and optimisation (all variants; the DSAC reference implementation's values).
hidden: 256             # width of every policy and critic layer
embed_dim: 64           # cosine features cos(pi * i * tau), i = 1..64, of the tau embedding
batch_size: 256         # transitions per gradient step
gamma: 0.99             # discount
soft_tau: 0.005         # target networks: theta_bar <- 0.995 theta_bar + 0.005 theta, every step
policy_lr: 0.0003       # Adam learning rate of the policy
critic_lr: 0.0003       # ... of both critics
alpha_lr: 0.0003        # ... of the temperature
auto_alpha: true        # tune the temperature towards target_entropy (E2DC does)
initial_alpha: 1.0      # auto_alpha's starting temperature (the references start at log_alpha = 0)
alpha: 0.2              # the fixed temperature when auto_alpha: false
temperature_loss: sac    # rlkit SAC's -mean(log_alpha * (log pi + H)) (set by the variant)
target_entropy: auto    # auto: -act_dim
huber_kappa: 1.0        # kappa of the quantile Huber loss
threads: auto           # threads of the learner (trainer, learner_node): auto = the machine's cores, or a number
precision: float        # the learner's large products: float, or bfloat16 (bf16 operands, f32 accumulation)
seed: 0                 # network initialisation and sampling; launch files pass seed:= here
# The target and the critic.
target_quantiles: 1     # M: fractions per next action in the target
target_actions: 1       # K: next actions per next state in the target (K = 1: plain IQN/DSAC)
target_policy: false     # draw next actions from a target policy (DSAC) rather than the online one

# Acting.
selection: sample       # one policy sample; ucb, mean, cvar: the best of ucb_candidates samples by that score

