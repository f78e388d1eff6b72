// Tests of the learner's agent registry alone: admission (max_agents, fair_share with its slack),
// counts levelled for a new or returning agent, the per-agent limits, live and silent agents,
// joining and forgetting.
#include "e2dc/train/agent_registry.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

namespace e2dc {
namespace train {
namespace {

constexpr uint64_t kUnlimited = std::numeric_limits<uint64_t>::max();

LoopSettings settings(int64_t shareSlack = 5, int64_t maxAgents = 8, double timeout = 30) {
  LoopSettings l;
  l.shareSlack = shareSlack;
  l.maxAgents = maxAgents;
  l.agentTimeout = timeout;
  return l;
}

// Admits and books one transition of `id` at `now`; returns the refusal ("" when taken).
std::string offer(AgentRegistry* r, const std::string& id, uint64_t seq, double now) {
  r->tick(now);
  const Admission a = r->admit(id);
  if (a.refusal.empty()) r->record(id, a, seq, now);
  return a.refusal;
}

TEST(AgentRegistry, AgentsJoinByARecordedTransitionOnce) {
  AgentRegistry r(settings());
  EXPECT_TRUE(r.agents().empty());
  const Admission a = r.admit("/a");
  EXPECT_FALSE(a.known);
  EXPECT_TRUE(r.agents().empty()) << "admit() alone registers nobody";
  r.record("/a", a, 1, 0);
  EXPECT_EQ(offer(&r, "/a", 2, 0), "");
  EXPECT_EQ(r.takeJoined(), std::vector<std::string>({"/a"}));
  EXPECT_TRUE(r.takeJoined().empty());
  const AgentRecord& rec = r.agents().at("/a");
  EXPECT_EQ(rec.accepted, 2u);
  EXPECT_EQ(rec.lastSeq, 2u);
  EXPECT_EQ(rec.count, 2);
  EXPECT_EQ(offer(&r, "/a", 1, 0), "") << "an old seq is taken";
  EXPECT_EQ(r.agents().at("/a").lastSeq, 2u) << "but the last seq never goes back";
}

TEST(AgentRegistry, AtMostMaxAgents) {
  AgentRegistry r(settings(1000, 2));
  EXPECT_EQ(offer(&r, "/a", 1, 0), "");
  EXPECT_EQ(offer(&r, "/b", 1, 0), "");
  const std::string why = offer(&r, "/c", 1, 0);
  EXPECT_NE(why.find("max_agents = 2"), std::string::npos) << why;
  EXPECT_FALSE(r.admit("/c").overShare);
  EXPECT_EQ(offer(&r, "/a", 2, 0), "") << "the known ones go on";
  EXPECT_EQ(r.agents().size(), 2u);
}

TEST(AgentRegistry, NoAgentRunsMoreThanTheSlackAheadOfTheSlowestLiveOne) {
  AgentRegistry r(settings(5));
  EXPECT_EQ(offer(&r, "/slow", 1, 0), "");
  uint64_t seq = 0;
  int taken = 0;
  std::string why;
  for (int i = 0; i < 20; ++i) {
    why = offer(&r, "/fast", ++seq, 0.01 * i);
    if (why.empty())
      ++taken;
    else
      --seq;
  }
  // /fast started level with /slow's count 1, so it may reach 1 + 5.
  EXPECT_EQ(taken, 5);
  EXPECT_NE(why.find("agent 5 transitions ahead of the slowest live agent"), std::string::npos)
      << why;
  EXPECT_NE(why.find("share_slack 5"), std::string::npos) << why;
  EXPECT_TRUE(r.admit("/fast").overShare);
  // Its limit says so before it tries: no room left; the slow agent has room up to 5 ahead.
  EXPECT_EQ(r.allowed("/fast"), seq);
  EXPECT_EQ(r.allowed("/slow"), 1u + (6 + 5 - 1));
  // The slow one moves: room for one more.
  EXPECT_EQ(offer(&r, "/slow", 2, 0.2), "");
  EXPECT_EQ(r.allowed("/fast"), seq + 1);
  EXPECT_EQ(offer(&r, "/fast", ++seq, 0.2), "");
}

TEST(AgentRegistry, ASilentAgentHoldsNobodyBackAndReturnsLevelled) {
  AgentRegistry r(settings(5));
  EXPECT_EQ(offer(&r, "/idle", 1, 0), "");
  uint64_t seq = 0;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(offer(&r, "/busy", ++seq, 0.1), "");
  EXPECT_NE(offer(&r, "/busy", seq + 1, 0.1), "");
  // Past kIdleSeconds of silence /idle no longer counts: /busy is alone, unlimited.
  const double later = 0.1 + AgentRegistry::kIdleSeconds + 0.01;
  EXPECT_EQ(offer(&r, "/busy", ++seq, later), "");
  EXPECT_EQ(r.allowed("/busy"), kUnlimited);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(offer(&r, "/busy", ++seq, later), "");
  // /idle comes back level with /busy, neither far behind (holding /busy) nor ahead.
  const Admission back = r.admit("/idle");
  EXPECT_TRUE(back.known);
  EXPECT_EQ(back.count, r.agents().at("/busy").count);
  r.record("/idle", back, 2, later);
  EXPECT_EQ(offer(&r, "/busy", ++seq, later), "") << "the returning agent holds nobody back";
}

TEST(AgentRegistry, ANewAgentStartsLevelWithTheLiveOnes) {
  AgentRegistry r(settings(5));
  for (uint64_t s = 1; s <= 4; ++s) EXPECT_EQ(offer(&r, "/a", s, 0), "");
  const Admission b = r.admit("/b");
  EXPECT_EQ(b.count, 4);
  r.record("/b", b, 1, 0);
  EXPECT_EQ(r.agents().at("/b").count, 5);
}

TEST(AgentRegistry, LimitsWithoutFairShareOrAlone) {
  LoopSettings l = settings(5);
  l.fairShare = false;
  AgentRegistry off(l);
  EXPECT_EQ(offer(&off, "/a", 1, 0), "");
  for (uint64_t s = 1; s <= 50; ++s) EXPECT_EQ(offer(&off, "/b", s, 0), "");
  EXPECT_EQ(off.allowed("/b"), kUnlimited);
  AgentRegistry alone(settings(5));
  for (uint64_t s = 1; s <= 50; ++s) EXPECT_EQ(offer(&alone, "/a", s, 0), "");
  EXPECT_EQ(alone.allowed("/a"), kUnlimited);
  EXPECT_EQ(alone.allowed("/nobody"), kUnlimited);
}

TEST(AgentRegistry, AllowancesInOnePassEqualEachAgentsOwn) {
  AgentRegistry r(settings(7));
  for (int i = 0; i < 60; ++i) {
    const double now = 0.001 * i;
    offer(&r, "/a", i + 1, now);
    if (i % 2 == 0) offer(&r, "/b", i / 2 + 1, now);
    if (i % 3 == 0) offer(&r, "/c", i / 3 + 1, now);
  }
  r.addKnown("/silent", -10.0);  // not live: counts for nobody's limit
  std::vector<uint64_t> all;
  r.allowances(&all);
  ASSERT_EQ(all.size(), r.agents().size());
  size_t i = 0;
  for (const auto& kv : r.agents()) EXPECT_EQ(all[i++], r.allowed(kv.first)) << kv.first;
  // /a is furthest ahead: the least room beyond its last seq.
  auto room = [&](const std::string& id) { return r.allowed(id) - r.agents().at(id).lastSeq; };
  EXPECT_LT(room("/a"), room("/c"));
}

TEST(AgentRegistry, SilentAgentsAreForgottenConfiguredOnesKept) {
  AgentRegistry r(settings(5, 8, 30));
  r.addKnown("/configured", 0);
  EXPECT_EQ(offer(&r, "/a", 1, 10), "");
  EXPECT_TRUE(r.forgetSilent(35).empty());
  EXPECT_EQ(r.forgetSilent(41), std::vector<std::string>({"/a"}));
  EXPECT_EQ(r.agents().count("/configured"), 1u);
  EXPECT_EQ(offer(&r, "/configured", 1, 50), "");
  EXPECT_TRUE(r.takeJoined() == std::vector<std::string>({"/a"}))
      << "a configured agent was known from the start";
  AgentRegistry never(settings(5, 8, 0));
  EXPECT_EQ(offer(&never, "/a", 1, 0), "");
  EXPECT_TRUE(never.forgetSilent(1e9).empty());
}

TEST(AgentRegistry, TheClockNeverGoesBack) {
  AgentRegistry r(settings(2));
  EXPECT_EQ(offer(&r, "/slow", 1, 10), "");
  EXPECT_EQ(offer(&r, "/fast", 1, 10), "");
  EXPECT_EQ(offer(&r, "/fast", 2, 10), "");
  EXPECT_NE(offer(&r, "/fast", 3, 10), "");
  // An arrival stamped in the past does not move the clock back: /slow, last heard at 10, is
  // silent at 11 whatever a late stamp says, and holds /fast back no more.
  r.tick(11);
  EXPECT_EQ(offer(&r, "/fast", 3, 5), "");
}

}  // namespace
}  // namespace train
}  // namespace e2dc
