// libFuzzer target: the nodes' message conversions and checks (src/nodes/conversions.h) on
// messages deserialized from arbitrary bytes by ros::serialization, as roscpp does for the agent's
// set_weights service and the learner's transitions topic. The first byte picks the message: even
// SetWeights::Request (requestToSnapshot, checkSnapshot against the fuzz learner's layout, the
// weights tag), odd Transition (the learner's path: train::oversized, messageToTransition, the
// transition tag, train::signTransition, the reward check and the replay buffer's add).
#include <ros/serialization.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "conversions.h"
#include "e2dc/SetWeights.h"
#include "e2dc/Transition.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/rl/signing.h"
#include "e2dc/train/transition.h"
#include "fuzz_setup.h"
#include "ros_wire.h"

namespace {

namespace rs = ros::serialization;

e2dc::Hmac& signer() {
  static e2dc::Hmac* mac = new e2dc::Hmac(e2dc::Key{std::vector<uint8_t>(32, 0x42)});
  return *mac;
}

template <class M>
bool deserialize(const uint8_t* data, size_t size, M* msg) {
  rs::IStream in(const_cast<uint8_t*>(data), static_cast<uint32_t>(size));
  try {
    rs::deserialize(in, *msg);
  } catch (const ros::Exception&) {
    return false;  // a stream overrun: roscpp drops such a message before any callback
  }
  return true;
}

void requireMessage(bool ok, const std::string& error, const char* what) {
  if (!ok && error.empty()) {
    std::fprintf(stderr, "%s refused without a message\n", what);
    std::abort();
  }
}

void setWeights(const uint8_t* data, size_t size) {
  if (!e2dc::fuzz::lengthsFit(data, size, "qqSIIQIs")) return;
  e2dc::SetWeights::Request req;
  if (!deserialize(data, size, &req)) return;
  e2dc::rl::WeightSnapshot snap;
  std::string error;
  const bool converted = e2dc::nodes::requestToSnapshot(req, &snap, &error);
  requireMessage(converted, error, "requestToSnapshot");
  if (!converted) return;
  e2dc::rl::signWeights(&signer(), 1, req.version, snap);
  if (!e2dc::rl::checkSnapshot(snap, e2dc::fuzz::learnerLayout(), &error)) {
    requireMessage(false, error, "checkSnapshot");
    return;
  }
  // What the agent accepts converts back to the same request.
  e2dc::SetWeights::Request back;
  e2dc::nodes::snapshotToRequest(snap, &back);
  back.run_id = req.run_id;  // the run id and the MAC travel beside the snapshot, not in it
  back.mac = req.mac;
  if (!(back == req)) {
    std::fprintf(stderr, "an accepted SetWeights request does not convert back to itself\n");
    std::abort();
  }
}

void transition(const uint8_t* data, size_t size) {
  // header (seq, stamp sec, nsec, frame_id), agent, seq, episode, step, observation, action,
  // reward, next_observation, terminal, truncated, policy_version, mac
  if (!e2dc::fuzz::lengthsFit(data, size, "iiissqqiIIiIbbqs")) return;
  e2dc::Transition t;
  if (!deserialize(data, size, &t)) return;
  // The learner node's path: the intake drops what is far too large for the task, the loop
  // checks the rest's MAC and values and the replay buffer stores it or says why not.
  const e2dc::rl::LearnerConfig& lc = e2dc::fuzz::learnerConfig();
  if (e2dc::train::oversized(e2dc::nodes::sizesOf(t), lc.obsDim, lc.actDim)) return;
  const e2dc::train::TransitionView v = e2dc::nodes::messageToTransition(t, 0.0);
  const e2dc::Tag tag = e2dc::train::signTransition(&signer(), v);
  (void)e2dc::tagMatches(tag, v.mac, v.macSize);
  std::string why = e2dc::checkFinite("reward", v.reward);
  if (!why.empty()) return;
  static e2dc::rl::ReplayBuffer* replay = new e2dc::rl::ReplayBuffer(lc.obsDim, lc.actDim, 16);
  const bool stored = replay->add(v.obs, static_cast<int>(v.obsSize), v.action,
                                  static_cast<int>(v.actionSize), static_cast<float>(v.reward),
                                  v.nextObs, static_cast<int>(v.nextObsSize), v.terminal, &why);
  requireMessage(stored, why, "ReplayBuffer::add");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1 || size > (1u << 24)) return 0;
  if (data[0] % 2 == 0)
    setWeights(data + 1, size - 1);
  else
    transition(data + 1, size - 1);
  return 0;
}
