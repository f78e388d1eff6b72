# One environment transition for the learner's replay buffer. Agents publish these on the learner's
# common `transitions` topic; the learner refuses wrong sizes and non-finite values.
std_msgs/Header header      # stamp: wall time when the agent formed it
string agent                # the agent's namespace; the learner calls <agent>/set_weights
uint64 seq                  # this agent's transition counter, from 1 (the learner echoes it back),
                            # or on from the learner's last_seq for its name where that is higher
uint64 episode              # simulator episode of the transition
uint32 step                 # episode step of next_observation (>= 1)
float32[] observation       # s (obs_dim values)
float32[] action            # a (act_dim values in [-1, 1]), the action the simulator applied
float32 reward              # r (task units)
float32[] next_observation  # s' (obs_dim values)
bool terminal               # s' ends the episode by a true termination (no bootstrap)
bool truncated              # s' was cut by the time limit (bootstraps; stored as non-terminal)
uint64 policy_version       # learner updates behind the policy that chose a
uint8[] mac                 # HMAC-SHA256 of every field above and header.stamp with the stack's key
                            # (key_file); empty without one. The learner refuses a wrong one.
