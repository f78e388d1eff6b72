# What the learner lets the agents do, so the update-to-data ratio holds: published on `progress`
# after every update and every received batch of transitions. An agent acts only while
#   transitions + (its last seq - its entry in last_seq) < allowed_transitions
# and, once listed, its seq < its entry in allowed (fair_share: no agent far ahead of the others);
# an agent not listed yet counts everything it published since its last listing as in flight and
# publishes at most newcomer_allowed of them before the learner lists it.
std_msgs/Header header
uint64 updates               # gradient steps taken
uint64 transitions           # transitions received (accepted) so far
uint64 allowed_transitions   # total transitions the learner takes before it must catch up
string[] agents              # agents heard from (their namespaces) ...
uint64[] last_seq            # ... and the last transition seq received from each
uint64[] allowed             # ... and the seq each may publish up to (its share of the ratio,
                             # with fair_share; the largest uint64 without)
uint64 newcomer_allowed      # transitions an agent not in `agents` may publish before it is listed
                             # (fair_share's share_slack: a newcomer starts level with the slowest
                             # live agent; the largest uint64 without fair_share)
