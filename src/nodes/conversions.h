// Conversions between the core's structs and the package's messages, and the size/finiteness
// checks the nodes apply to what arrives from outside. No logic beyond copying and checking.
#pragma once

#include <string>
#include <vector>

#include "e2dc/QuantileSummary.h"
#include "e2dc/SetWeights.h"
#include "e2dc/rl/actor.h"
#include "e2dc/rl/weight_snapshot.h"
#include "e2dc/util/check_values.h"

namespace e2dc {
namespace nodes {

// "" when v has `expected` finite values; else why not, naming `what` and the first bad index.
inline std::string checkVector(const char* what, const std::vector<float>& v, size_t expected) {
  return checkValues(what, v.data(), v.size(), expected);
}

void snapshotToRequest(const rl::WeightSnapshot& snap, SetWeights::Request* req);
// Refuses a request whose layout arrays disagree in length; the layout itself is the actor's to
// check.
bool requestToSnapshot(const SetWeights::Request& req, rl::WeightSnapshot* snap,
                       std::string* error);

// Fills everything of the summary that the decision holds (not the header, episode, step, flags).
void decisionToSummary(const rl::Decision& d, QuantileSummary* msg);

}  // namespace nodes
}  // namespace e2dc
