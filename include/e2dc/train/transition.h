// A transition on its way between the agent and the learner, in the two forms the loops hold:
// TransitionRecord (the agent's own copy, as it publishes it) and TransitionView (views into what
// arrived at the learner, the one type the MAC is computed from), its MAC, and the learner's rule
// for dropping one on arrival. The message forms are the nodes' conversions
// (src/nodes/conversions.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "e2dc/util/hmac.h"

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

  // Points the three arrays at these vectors' values (a record's, a received message's).
  void setArrays(const std::vector<float>& observation, const std::vector<float>& act,
                 const std::vector<float>& nextObservation) {
    obs = observation.data();
    obsSize = observation.size();
    action = act.data();
    actionSize = act.size();
    nextObs = nextObservation.data();
    nextObsSize = nextObservation.size();
  }
};

struct TransitionRecord {
  uint64_t seq = 0, episode = 0, policyVersion = 0;
  uint32_t step = 0;
  std::vector<float> obs, action, nextObs;
  float reward = 0;
  bool terminal = false, truncated = false;
};

// A view of r as it arrives from `agent` (nothing copied; no MAC).
TransitionView viewOf(const TransitionRecord& r, const std::string* agent);

// The MAC of a transition (authenticated mode): a message-kind label (the weight push's is
// rl/signing.h's), then every field of the view but the arrival time and the MAC itself, in a
// fixed order with explicit lengths (util/hmac.h); the reward as the message's float32. A receiver
// recomputes it from what arrived and compares it with tagMatches().
Tag signTransition(Hmac* mac, const TransitionView& t);  // a signer kept by the caller
Tag signTransition(const Key& key, const TransitionView& t);

// The sizes of a transition as it arrives (values; bytes for the agent name and the MAC).
struct TransitionSizes {
  size_t obs = 0, action = 0, nextObs = 0, agent = 0, mac = 0;
};
// Far too large to be one of this task's transitions (any array beyond twice its size plus 64
// values, an agent name beyond 4096 bytes, a MAC beyond 64): the learner drops it on arrival,
// before it can queue. A slightly wrong size is not oversized: the loop refuses it with its
// reason.
bool oversized(const TransitionSizes& s, int obsDim, int actDim);
// The bytes a transition holds while it waits for the training thread: its arrays, its name and
// MAC, and `fixed` for the message itself.
size_t queuedBytes(const TransitionSizes& s, size_t fixed);

}  // namespace train
}  // namespace e2dc
