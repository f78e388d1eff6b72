// The HMAC-SHA256 tags of the stack's two authenticated messages, computed from plain values so
// the core needs no ROS: a weight push (learner -> agent, SetWeights) and a transition (agent ->
// learner). Each tag starts with a message-kind label, so a tag of one kind never verifies as the
// other, and covers every field in a fixed order with explicit lengths (util/hmac.h).
//
// A receiver recomputes the tag from the fields it received and compares it with tagMatches().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "e2dc/rl/weight_snapshot.h"
#include "e2dc/util/hmac.h"

namespace e2dc {
namespace rl {

// Covers runId (the learner run that sent the weights), version (the request's version), the
// layout (count, then each tensor's name, rows, cols and offset) and the float data, bit for bit.
// snap.version is not read: pass the version the message carries.
Tag signWeights(const Key& key, uint64_t runId, uint64_t version, const WeightSnapshot& snap);
Tag signWeights(Hmac* mac, uint64_t runId, uint64_t version, const WeightSnapshot& snap);

// The fields of one e2dc/Transition message, as views: nothing is copied. Pointers may be null
// when their size is 0.
struct TransitionFields {
  const char* agent = nullptr;  // the agent's namespace (Transition.agent)
  size_t agentSize = 0;
  uint64_t seq = 0;
  uint64_t episode = 0;
  uint32_t step = 0;
  const float* observation = nullptr;
  size_t observationSize = 0;
  const float* action = nullptr;
  size_t actionSize = 0;
  float reward = 0;
  const float* nextObservation = nullptr;
  size_t nextObservationSize = 0;
  bool terminal = false;
  bool truncated = false;
  uint64_t policyVersion = 0;
  uint64_t stampNs = 0;  // header.stamp in nanoseconds (ros::Time::toNSec())
};

Tag signTransition(const Key& key, const TransitionFields& t);
// The same with a signer kept by the caller: no allocation per transition.
Tag signTransition(Hmac* mac, const TransitionFields& t);

}  // namespace rl
}  // namespace e2dc
