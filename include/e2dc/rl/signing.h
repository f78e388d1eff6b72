// The HMAC-SHA256 tag of a weight push (learner -> agent, SetWeights), computed from plain values
// so the core needs no ROS; the other authenticated message, a transition (agent -> learner), has
// its tag beside its type (train/transition.h). Each tag starts with a message-kind label, so a
// tag of one kind never verifies as the other, and covers every field in a fixed order with
// explicit lengths (util/hmac.h).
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

}  // namespace rl
}  // namespace e2dc
