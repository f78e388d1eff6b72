# The agent's answer to one observation. Published by the agent on `action`. A lockstep simulator
# steps once per action whose (episode, step) names its current observation and ignores the rest;
# a realtime simulator applies the latest action at every step.
std_msgs/Header header    # stamp: wall time of the decision
uint64 episode            # episode of the observation this answers
uint32 step               # step of the observation this answers
float32[] action          # act_dim values in [-1, 1]; the simulator scales them to the actuators
uint64 policy_version     # learner updates behind the policy that chose it (0: initial weights)
bool random               # a uniform-random warm-up action, not the policy's
