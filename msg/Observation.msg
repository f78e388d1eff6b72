# One simulator step as the agent sees it. Published by a simulator on `observation`, once per
# step, and again (same episode and step) every resend_period seconds while a lockstep simulator
# waits for the action that answers it.
std_msgs/Header header    # stamp: wall time of the step; frame_id: the task name
uint64 episode            # this simulator's episode counter, from 0
uint32 step               # steps taken in this episode: 0 for the first observation after a reset
float32[] observation     # the task's observation vector (obs_dim values; see docs/ros.md per task)
float32[] applied_action  # the action (act_dim values in [-1, 1]) whose step led here; empty at step 0
float32 reward            # reward of that step (task units, per step); 0 at step 0
bool terminal             # the episode ended in a true termination: the learner does not bootstrap
bool truncated            # the time limit cut the episode: the learner still bootstraps
# The reward split into the task's own terms (task units, per step), which sum to reward: the
# names (e.g. forward, control, healthy, contact for the MuJoCo locomotion tasks; e2dc_task_info
# lists a task's) and the values, in the same order. Both may be empty: a task need not split it.
string[] reward_term_names
float32[] reward_terms    # one per name; all 0 at step 0
