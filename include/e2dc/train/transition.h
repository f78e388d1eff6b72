// A transition on its way between the agent and the learner, in the two forms the loops hold:
// TransitionRecord (the agent's own copy, as it publishes it) and TransitionView (views into what
// arrived at the learner), and the one list of fields their MAC covers (rl/signing.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "e2dc/rl/signing.h"

namespace e2dc {
namespace train {

// One transition as it arrives (views into the caller's arrays).
struct TransitionView {
  const std::string* agent = nullptr;
  uint64_t seq = 0;
  const float* obs = nullptr;
  size_t obsSize = 0;
  const float* action = nullptr;
  size_t actionSize = 0;
  double reward = 0;
  const float* nextObs = nullptr;
  size_t nextObsSize = 0;
  bool terminal = false, truncated = false;
  double now = 0;  // arrival time, seconds on the loop's clock
  // What the MAC covers besides the above (authenticated mode), and the MAC.
  uint64_t episode = 0, policyVersion = 0, stampNs = 0;
  uint32_t step = 0;
  const uint8_t* mac = nullptr;
  size_t macSize = 0;
};

struct TransitionRecord {
  uint64_t seq = 0, episode = 0, policyVersion = 0;
  uint32_t step = 0;
  std::vector<float> obs, action, nextObs;
  float reward = 0;
  bool terminal = false, truncated = false;
};

// A record as the learner will see it, published by `agent` with header stamp stampNs (no MAC).
TransitionView viewOf(const TransitionRecord& r, const std::string& agent, uint64_t stampNs);
// What a transition's MAC covers.
rl::TransitionFields signedFields(const TransitionView& t);

}  // namespace train
}  // namespace e2dc
