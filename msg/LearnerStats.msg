# The learner's progress, published on `stats` every stats_period seconds and after each checkpoint.
std_msgs/Header header
uint64 updates                  # gradient steps taken (the weights version)
uint64 transitions              # transitions accepted into the replay buffer, ever
uint64 refused                  # transitions refused for any reason, ever (sizes, values, the
                                # MAC, fair_share, max_agents; some counted apart below)
uint64 replay_size              # transitions held now
uint64 replay_capacity          # most transitions held
uint64 learning_starts          # transitions before the first update
float64 update_to_data          # updates / (transitions - learning_starts) so far; 0 before
float64 update_to_data_target   # the configured ratio
float64 updates_per_second      # over the last stats period
float64 transitions_per_second  # accepted, over the last stats period
# Of the latest update (0 before the first):
float64 critic1_loss            # quantile Huber (or MSE) loss of critic 1
float64 critic2_loss            # ... of critic 2
float64 policy_loss             # mean(alpha * log pi - min(Q1, Q2))
float64 alpha_loss              # temperature loss (0 with a fixed temperature)
float64 alpha                   # temperature
float64 log_prob                # mean log pi(a~|s) of the batch (nats)
float64 q                       # mean min(Q1, Q2)(s, a~) (return units)
float64 z_std                   # mean std of critic 1's N predicted quantiles (return units)
uint32 agents                   # agents heard from
uint64 episodes                 # episodes ended in the transitions received (terminal or truncated)
float64 recent_return           # mean undiscounted return of the last 20 of them (exploring policy)
uint64 weights_version          # version last pushed to the agents
uint64 weight_pushes            # successful pushes (one per agent per push)
uint64 weight_push_failures     # pushes an agent refused or that did not reach it
uint64 weight_push_timeouts     # ... of them, calls unanswered after push_timeout (training went on)
uint64 run_id                   # this learner process's random run id (agents order versions per run)
bool authenticated              # a key_file is in use: unsigned transitions are refused
uint64 unauthenticated          # transitions refused for a missing or wrong MAC (of refused)
uint64 over_share               # transitions refused by fair_share (of refused)
uint64 dropped                  # transitions dropped before the training thread saw them:
                                # larger than this task's, or beyond transition_queue_bytes
string checkpoint               # checkpoint path ('' when checkpoints are off)
uint64 checkpoint_updates       # updates in the last checkpoint written (0: none yet)
bool resumed                    # this learner started from a checkpoint
uint64 resumed_updates          # updates restored from it
uint64 resumed_replay_size      # replay transitions restored from it
uint64 resumes                  # times this run has been resumed after a learner restart
uint64 lost                     # transitions the agents sent that no replay holds because of those
                                # restarts: accepted after the last save, in flight, or sent while
                                # the learner was away (train/transition_ledger.h)
