// Conversions between the core's structs and the package's messages, and the size/finiteness
// checks the nodes apply to what arrives from outside. No logic beyond copying and checking. Each
// message's fields are copied here and nowhere else: the nodes, the message fuzzer
// (fuzz/messages_fuzzer.cpp) and the tests all call these.
#pragma once

#include <string>
#include <vector>

#include "e2dc/QuantileSummary.h"
#include "e2dc/SetWeights.h"
#include "e2dc/Transition.h"
#include "e2dc/rl/actor.h"
#include "e2dc/rl/weight_snapshot.h"
#include "e2dc/train/transition.h"
#include "e2dc/util/check_values.h"

namespace e2dc {
namespace nodes {

// "" when v has `expected` finite values; else why not, naming `what` and the first bad index.
inline std::string checkVector(const char* what, const std::vector<float>& v, size_t expected) {
  return checkValues(what, v.data(), v.size(), expected);
}

// A snapshot into a message with SetWeights' weight fields (SetWeights::Request,
// GetWeights::Response) and back. The way back refuses layout arrays that disagree in length; the
// layout itself is the actor's to check.
template <class M>
void snapshotToMessage(const rl::WeightSnapshot& snap, M* m) {
  m->version = snap.version;
  const size_t n = snap.layout.size();
  m->names.resize(n);
  m->rows.resize(n);
  m->cols.resize(n);
  m->offsets.resize(n);
  for (size_t i = 0; i < n; ++i) {
    m->names[i] = snap.layout[i].name;
    m->rows[i] = static_cast<uint32_t>(snap.layout[i].rows);
    m->cols[i] = static_cast<uint32_t>(snap.layout[i].cols);
    m->offsets[i] = snap.layout[i].offset;
  }
  m->data = snap.data;
}

template <class M>
bool messageToSnapshot(const M& m, rl::WeightSnapshot* snap, std::string* error) {
  const size_t n = m.names.size();
  if (m.rows.size() != n || m.cols.size() != n || m.offsets.size() != n) {
    *error = "layout arrays disagree: " + std::to_string(n) + " names, " +
             std::to_string(m.rows.size()) + " rows, " + std::to_string(m.cols.size()) + " cols, " +
             std::to_string(m.offsets.size()) + " offsets";
    return false;
  }
  snap->version = m.version;
  snap->layout.resize(n);
  for (size_t i = 0; i < n; ++i) {
    snap->layout[i].name = m.names[i];
    snap->layout[i].rows = static_cast<int>(m.rows[i]);
    snap->layout[i].cols = static_cast<int>(m.cols[i]);
    snap->layout[i].offset = static_cast<size_t>(m.offsets[i]);
  }
  snap->data = m.data;
  return true;
}

inline void snapshotToRequest(const rl::WeightSnapshot& snap, SetWeights::Request* req) {
  snapshotToMessage(snap, req);
}
inline bool requestToSnapshot(const SetWeights::Request& req, rl::WeightSnapshot* snap,
                              std::string* error) {
  return messageToSnapshot(req, snap, error);
}

// Fills everything of the summary that the decision holds (not the header, episode, step, flags).
void decisionToSummary(const rl::Decision& d, QuantileSummary* msg);

// The agent's transition as the message it publishes by `agent`, with header stamp `stamp` (the
// MAC is the caller's: it signs messageToTransition of this message).
void transitionToMessage(const train::TransitionRecord& r, const std::string& agent,
                         const ros::Time& stamp, Transition* m);
// A received message as the learner loop takes it, arriving at `now` (seconds on the loop's
// clock): views into m, valid while m lives and is not changed. What the MAC covers is the
// view's (train::signTransition), so signing and checking read the same fields.
train::TransitionView messageToTransition(const Transition& m, double now);
// The sizes of a received message, before any value is read (train::oversized).
train::TransitionSizes sizesOf(const Transition& m);

}  // namespace nodes
}  // namespace e2dc
