#include "e2dc/train/transition.h"

#include <algorithm>

namespace e2dc {
namespace train {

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

namespace {
// A new encoding gets a new label, so old and new tags never match.
constexpr char kTransitionLabel[] = "e2dc transition v1";
}  // namespace

Tag signTransition(Hmac* mac, const TransitionView& t) {
  mac->putString(kTransitionLabel, sizeof kTransitionLabel - 1);
  mac->putString(t.agent ? t.agent->data() : "", t.agent ? t.agent->size() : 0);
  mac->putU64(t.seq).putU64(t.episode).putU32(t.step);
  mac->putFloats(t.obs, t.obsSize)
      .putFloats(t.action, t.actionSize)
      .putFloat(static_cast<float>(t.reward))
      .putFloats(t.nextObs, t.nextObsSize);
  mac->putBool(t.terminal).putBool(t.truncated).putU64(t.policyVersion).putU64(t.stampNs);
  return mac->finish();
}

Tag signTransition(const Key& key, const TransitionView& t) {
  Hmac mac(key);
  return signTransition(&mac, t);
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
