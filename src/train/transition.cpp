#include "e2dc/train/transition.h"

namespace e2dc {
namespace train {

TransitionView viewOf(const TransitionRecord& r, const std::string& agent, uint64_t stampNs) {
  TransitionView t;
  t.agent = &agent;
  t.seq = r.seq;
  t.episode = r.episode;
  t.step = r.step;
  t.obs = r.obs.data();
  t.obsSize = r.obs.size();
  t.action = r.action.data();
  t.actionSize = r.action.size();
  t.reward = r.reward;
  t.nextObs = r.nextObs.data();
  t.nextObsSize = r.nextObs.size();
  t.terminal = r.terminal;
  t.truncated = r.truncated;
  t.policyVersion = r.policyVersion;
  t.stampNs = stampNs;
  return t;
}

rl::TransitionFields signedFields(const TransitionView& t) {
  rl::TransitionFields f;
  f.agent = t.agent ? t.agent->data() : "";
  f.agentSize = t.agent ? t.agent->size() : 0;
  f.seq = t.seq;
  f.episode = t.episode;
  f.step = t.step;
  f.observation = t.obs;
  f.observationSize = t.obsSize;
  f.action = t.action;
  f.actionSize = t.actionSize;
  f.reward = static_cast<float>(t.reward);  // the message's float32
  f.nextObservation = t.nextObs;
  f.nextObservationSize = t.nextObsSize;
  f.terminal = t.terminal;
  f.truncated = t.truncated;
  f.policyVersion = t.policyVersion;
  f.stampNs = t.stampNs;
  return f;
}

}  // namespace train
}  // namespace e2dc
