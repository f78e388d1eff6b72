# What the learner lets the agents do, so the update-to-data ratio holds: published on `progress`
# after every update and every received batch of transitions. An agent acts only while
#   transitions + (its last seq - its entry in last_seq) < allowed_transitions.
std_msgs/Header header
uint64 updates               # gradient steps taken
uint64 transitions           # transitions received (accepted) so far
uint64 allowed_transitions   # total transitions the learner takes before it must catch up
string[] agents              # agents heard from (their namespaces) ...
uint64[] last_seq            # ... and the last transition seq received from each
