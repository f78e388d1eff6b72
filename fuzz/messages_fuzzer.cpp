// libFuzzer target: the nodes' message conversions and checks (src/nodes/conversions.h) on
// messages deserialized from arbitrary bytes by ros::serialization, as roscpp does for the agent's
// set_weights service and the learner's transitions topic. The first byte picks the message: even
// SetWeights::Request (requestToSnapshot, checkSnapshot against the fuzz learner's layout, the
// weights tag), odd Transition (checkVector, checkFinite, the transition tag).
#include <ros/serialization.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "conversions.h"
#include "e2dc/SetWeights.h"
#include "e2dc/Transition.h"
#include "e2dc/rl/signing.h"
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
  const int obsDim = e2dc::fuzz::learnerConfig().obsDim,
            actDim = e2dc::fuzz::learnerConfig().actDim;
  std::string why = e2dc::nodes::checkVector("observation", t.observation, obsDim);
  why += e2dc::nodes::checkVector("action", t.action, actDim);
  why += e2dc::nodes::checkVector("next_observation", t.next_observation, obsDim);
  why += e2dc::checkFinite("reward", t.reward);
  e2dc::rl::TransitionFields f;
  f.agent = t.agent.data();
  f.agentSize = t.agent.size();
  f.seq = t.seq;
  f.episode = t.episode;
  f.step = t.step;
  f.observation = t.observation.data();
  f.observationSize = t.observation.size();
  f.action = t.action.data();
  f.actionSize = t.action.size();
  f.reward = t.reward;
  f.nextObservation = t.next_observation.data();
  f.nextObservationSize = t.next_observation.size();
  f.terminal = t.terminal;
  f.truncated = t.truncated;
  f.policyVersion = t.policy_version;
  f.stampNs = t.header.stamp.toNSec();
  e2dc::rl::signTransition(&signer(), f);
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
