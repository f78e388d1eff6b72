#include "e2dc/train/transition.h"

#include <algorithm>

namespace e2dc {
namespace train {

void TransitionView::setArrays(const std::vector<float>& observation, const std::vector<float>& act,
                               const std::vector<float>& nextObservation) {
  obs = observation.data();
  obsSize = observation.size();
  action = act.data();
  actionSize = act.size();
  nextObs = nextObservation.data();
  nextObsSize = nextObservation.size();
}

TransitionView viewOf(const TransitionRecord& r, const std::string* agent) {
  TransitionView t;
  t.agent = agent;
  t.seq = r.seq;
  t.episode = r.episode;
  t.step = r.step;
  t.setArrays(r.obs, r.action, r.nextObs);
  t.reward = r.reward;
  t.terminal = r.terminal;
  t.truncated = r.truncated;
  t.policyVersion = r.policyVersion;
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

bool oversized(const TransitionSizes& s, int obsDim, int actDim) {
  auto tooLarge = [](size_t n, int expected) {
    return n > 2 * static_cast<size_t>(std::max(expected, 0)) + 64;
  };
  return tooLarge(s.obs, obsDim) || tooLarge(s.nextObs, obsDim) || tooLarge(s.action, actDim) ||
         s.agent > 4096 || s.mac > 64;
}

size_t queuedBytes(const TransitionSizes& s, size_t fixed) {
  return fixed + sizeof(float) * (s.obs + s.nextObs + s.action) + s.agent + s.mac;
}

}  // namespace train
}  // namespace e2dc
