// The agents a learner knows, and fair_share's per-agent limits.
//
// An agent becomes known by its first admitted and stored transition, or from the start by the
// `agents` setting (addKnown: never forgotten); at most max_agents are known at once, and one
// silent for agent_timeout seconds is forgotten (forgetSilent).
//
// fair_share: no agent runs more than share_slack transitions ahead of the slowest agent heard from
// in the last kIdleSeconds (counted from when each joined): a flooding agent thus takes no more
// than a live agent's share of the buffer and of the allowance, and a dead agent holds nobody back
// for more than half a second. An agent's count starts (a new agent) or resumes (one silent for a
// while) level with the least of the live others, so it neither races ahead nor holds them back.
// The price: the agents collect at the pace of the slowest live one (fair_share: false for
// trusted agents of very different speeds).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "e2dc/train/settings.h"

namespace e2dc {
namespace train {

struct AgentRecord {
  uint64_t lastSeq = 0;      // the highest seq accepted from it
  uint64_t accepted = 0;     // its transitions in the buffer, ever
  double episodeReturn = 0;  // of its current episode
  int64_t count = 0;         // accepted since it joined, levelled on joining (fair_share)
  double lastHeard = 0;      // when its last transition was accepted
  bool configured = false;   // named by the `agents` setting: never forgotten
};

// What admit() decided about one transition from an agent; record() books it once stored.
struct Admission {
  std::string refusal;     // empty: admitted; else why not (max_agents, fair_share)
  bool overShare = false;  // refused for running ahead of the others (fair_share)
  bool known = false;      // the agent was known before
  int64_t count = 0;       // the agent's count before this transition (levelled when it resumes)
};

class AgentRegistry {
 public:
  static constexpr double kIdleSeconds = 0.5;  // an agent silent this long is not live

  explicit AgentRegistry(const LoopSettings& loop);

  // Advances the clock that says which agents are live (never backwards).
  void tick(double now);
  // Whether agent `id` may add one transition now (after tick() with its arrival time).
  Admission admit(const std::string& id) const;
  // Books an admitted transition of `id` that was stored: its count, seq and arrival time. A new
  // agent becomes known (and is named by takeJoined). Returns its record.
  AgentRecord& record(const std::string& id, const Admission& admission, uint64_t seq, double now);

  // The seq agent `id` may publish up to under fair_share (the largest uint64 when it is unknown,
  // alone among the live agents, or fair_share is off: then the global allowance alone applies).
  uint64_t allowed(const std::string& id) const;
  // allowed() of every agent, in agents() order, in one pass.
  void allowances(std::vector<uint64_t>* out) const;
  // The transitions an agent not known yet may send before it is refused for running ahead: it
  // starts level with the slowest live agent, so share_slack (the largest uint64 without
  // fair_share).
  uint64_t newcomerAllowance() const;

  // An agent to push weights to before it is heard from (the `agents` setting).
  void addKnown(const std::string& id, double now);
  // Forgets the agents (not configured ones) silent for agent_timeout seconds; returns their names.
  std::vector<std::string> forgetSilent(double now);
  // The agents that became known by a transition since the last call.
  std::vector<std::string> takeJoined() { return std::move(joined_); }

  const std::map<std::string, AgentRecord>& agents() const { return agents_; }

 private:
  bool live(const AgentRecord& a) const { return clock_ - a.lastHeard <= kIdleSeconds; }
  // The least count among the live agents other than *except (-1: none).
  int64_t leastLiveCount(const std::string* except) const;
  uint64_t allowedGiven(const AgentRecord& a, int64_t leastOfOthers) const;

  int64_t maxAgents_, shareSlack_;
  bool fairShare_;
  double timeout_;
  double clock_ = 0;  // the latest arrival time seen
  std::map<std::string, AgentRecord> agents_;
  std::vector<std::string> joined_;
};

}  // namespace train
}  // namespace e2dc
