# The return distribution behind one decision, published by the agent on `quantiles` with every
# action the actor decided (none for a warm-up action, which is uniform-random): for each of L
# candidate actions drawn from the policy, the quantiles of min(Z1, Z2) at
# summary_quantiles fractions, their mean and std, and the score the rule chose by. Flattened arrays
# are row-major; a scalar critic (variant sac) has summary_quantiles = 0 and empty values.
std_msgs/Header header      # stamp: wall time of the decision
uint64 episode              # episode of the observation decided on
uint32 step                 # step of the observation decided on
uint64 policy_version       # learner updates behind the weights used
uint32 candidates           # L: candidate actions (1 for rules sample and deterministic)
uint32 action_dim           # A: values per action
uint32 summary_quantiles    # quantiles per candidate in this message: the agent's summary_quantiles
                            # setting (not the critic's num_quantiles); 0 for a scalar critic
uint32 chosen               # index of the candidate acted on (argmax of score)
string rule                 # how the action was chosen: ucb | mean | cvar (argmax over L scored
                            # candidates), sample (one policy sample), deterministic (tanh(mu))
float32 lambda              # the lambda rule ucb scored with; 0 for every other rule
float32 risk_level          # the lowest fraction of quantiles rule cvar averaged; 0 otherwise
bool random                 # false: a warm-up action has no decision, so no summary
float32[] fractions         # summary_quantiles fractions: (n + 0.5) / N, or this decision's draws
float32[] actions           # L x A candidate actions in [-1, 1]
float32[] mean              # L mean returns (task reward units, discounted)
float32[] std               # L population std of each candidate's quantiles
float32[] score             # L scores: ucb mean + lambda * std; mean: mean; cvar: mean of the
                            # lowest ceil(risk_level * N) quantiles; sample, deterministic: mean
float32[] values            # L x N return quantiles, non-decreasing along each row
