#include "e2dc/train/agent_registry.h"

#include <algorithm>
#include <limits>

namespace e2dc {
namespace train {

AgentRegistry::AgentRegistry(const LoopSettings& loop)
    : maxAgents_(loop.maxAgents),
      shareSlack_(loop.shareSlack),
      fairShare_(loop.fairShare),
      timeout_(loop.agentTimeout) {}

void AgentRegistry::tick(double now) {
  clock_ = std::max(clock_, now);
}

Admission AgentRegistry::admit(const std::string& id) const {
  Admission a;
  auto it = agents_.find(id);
  a.known = it != agents_.end();
  if (!a.known && agents_.size() >= static_cast<size_t>(maxAgents_)) {
    a.refusal = "the learner already has max_agents = " + std::to_string(maxAgents_) + " agents";
    return a;
  }
  const int64_t least = leastLiveCount(&id);
  a.count = a.known ? it->second.count : std::max<int64_t>(least, 0);
  if (a.known && !live(it->second)) a.count = std::max(a.count, least);
  if (fairShare_ && least >= 0 && a.count - least >= shareSlack_) {
    a.refusal = "agent " + std::to_string(a.count - least) +
                " transitions ahead of the slowest live agent (fair_share, share_slack " +
                std::to_string(shareSlack_) + ")";
    a.overShare = true;
  }
  return a;
}

AgentRecord& AgentRegistry::record(const std::string& id, const Admission& admission, uint64_t seq,
                                   double now) {
  if (!admission.known) joined_.push_back(id);
  AgentRecord& a = agents_[id];
  a.count = admission.count + 1;
  a.lastSeq = std::max(a.lastSeq, seq);
  a.lastHeard = now;
  ++a.accepted;
  return a;
}

int64_t AgentRegistry::leastLiveCount(const std::string* except) const {
  int64_t least = -1;
  for (const auto& kv : agents_) {
    if ((except && kv.first == *except) || !live(kv.second)) continue;
    if (least < 0 || kv.second.count < least) least = kv.second.count;
  }
  return least;
}

uint64_t AgentRegistry::allowedGiven(const AgentRecord& a, int64_t leastOfOthers) const {
  if (!fairShare_ || leastOfOthers < 0)  // off, or no other live agent
    return std::numeric_limits<uint64_t>::max();
  const int64_t room = std::max<int64_t>(0, leastOfOthers + shareSlack_ - a.count);
  return a.lastSeq + static_cast<uint64_t>(room);
}

uint64_t AgentRegistry::allowed(const std::string& id) const {
  auto it = agents_.find(id);
  if (it == agents_.end()) return std::numeric_limits<uint64_t>::max();
  return allowedGiven(it->second, leastLiveCount(&id));
}

uint64_t AgentRegistry::newcomerAllowance() const {
  return fairShare_ ? static_cast<uint64_t>(shareSlack_) : std::numeric_limits<uint64_t>::max();
}

void AgentRegistry::allowances(std::vector<uint64_t>* out) const {
  // One pass for the least live count and the least but the holder's; each agent's "least of
  // the others" is one of the two. (allowed() per agent would be quadratic, and this runs after
  // every update.)
  int64_t least = -1, second = -1;
  const std::string* holder = nullptr;
  for (const auto& kv : agents_) {
    if (!live(kv.second)) continue;
    const int64_t c = kv.second.count;
    if (least < 0 || c < least) {
      second = least;
      least = c;
      holder = &kv.first;
    } else if (second < 0 || c < second) {
      second = c;
    }
  }
  out->clear();
  for (const auto& kv : agents_)
    out->push_back(allowedGiven(kv.second, &kv.first == holder ? second : least));
}

void AgentRegistry::addKnown(const std::string& id, double now) {
  AgentRecord& a = agents_[id];
  a.configured = true;
  a.lastHeard = now;
}

std::vector<std::string> AgentRegistry::forgetSilent(double now) {
  std::vector<std::string> gone;
  if (!(timeout_ > 0)) return gone;
  for (auto it = agents_.begin(); it != agents_.end();) {
    if (!it->second.configured && now - it->second.lastHeard > timeout_) {
      gone.push_back(it->first);
      it = agents_.erase(it);
    } else {
      ++it;
    }
  }
  return gone;
}

}  // namespace train
}  // namespace e2dc
