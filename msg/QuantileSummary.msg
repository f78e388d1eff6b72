# The return distribution behind one decision, published by the agent on `quantiles` with every
# action: for each of L candidate actions drawn from the policy, the quantiles of min(Z1, Z2) at N
# fixed fractions, their mean and std, and the UCB score mean + ucb_lambda * std. Flattened arrays
# are row-major; a scalar critic (variant sac) has N = 0 and empty values.
std_msgs/Header header    # stamp: wall time of the decision
uint64 episode            # episode of the observation decided on
uint32 step               # step of the observation decided on
uint64 policy_version     # learner updates behind the weights used
uint32 candidates         # L: candidate actions (1 without UCB or in evaluation)
uint32 action_dim         # A: values per action
uint32 num_quantiles      # N: quantiles per candidate (0 for a scalar critic)
uint32 chosen             # index of the candidate acted on (argmax of score under UCB)
bool ucb                  # the candidates were scored by UCB (false: one sample / deterministic)
bool random               # the action sent was a uniform-random warm-up action instead
float32 ucb_lambda        # lambda of the score
float32[] fractions       # N quantile fractions tau_n = (n + 0.5) / N
float32[] actions         # L x A candidate actions in [-1, 1]
float32[] mean            # L mean returns (task reward units, discounted)
float32[] std             # L population std of each candidate's N quantiles
float32[] score           # L UCB scores mean + ucb_lambda * std
float32[] values          # L x N return quantiles, non-decreasing along each row
