// Tests of the learner side's schedule without ROS: the update-to-data ratio held at any ratio,
// learning_starts, the allowance and its slack, refusals, per-agent bookkeeping, checkpoints by
// count and by time, and resuming.
#include "e2dc/train/learner_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace e2dc {
namespace train {
namespace {

Settings small(double ratio = 1.0) {
  Settings s;
  std::string error;
  EXPECT_TRUE(settingsFrom({{"variant", "e2dc"},
                            {"task", "cartpole"},
                            {"hidden", "8"},
                            {"embed_dim", "4"},
                            {"batch_size", "4"},
                            {"num_quantiles", "4"},
                            {"target_quantiles", "2"},
                            {"target_actions", "2"},
                            {"threads", "1"},
                            {"warmup_steps", "10"},
                            {"replay_capacity", "1000"},
                            {"utd_slack", "3"},
                            {"push_every", "5"}},
                           kLearnerNode, &s, &error))
      << error;
  s.loop.updatesPerStep = ratio;
  return s;
}

struct Feed {
  std::string agent = "/actor_0";
  uint64_t seq = 0;
  std::vector<float> obs{0.1f, 0.2f, 0.3f, 0.4f}, act{0.5f}, next{0.2f, 0.3f, 0.4f, 0.5f};
  TransitionView view(double reward = 1.0, bool terminal = false) {
    TransitionView t;
    t.agent = &agent;
    t.seq = ++seq;
    t.obs = obs.data();
    t.obsSize = obs.size();
    t.action = act.data();
    t.actionSize = act.size();
    t.reward = reward;
    t.nextObs = next.data();
    t.nextObsSize = next.size();
    t.terminal = terminal;
    return t;
  }
};

std::unique_ptr<LearnerLoop> make(const Settings& s) {
  std::string error;
  auto l = LearnerLoop::create(s, nullptr, &error);
  EXPECT_TRUE(l) << error;
  return l;
}

class Ratio : public ::testing::TestWithParam<double> {};

TEST_P(Ratio, UpdatesFollowTheRatioAfterLearningStarts) {
  const double ratio = GetParam();
  auto loop = make(small(ratio));
  Feed f;
  const int64_t starts = 10;  // max(warmup_steps 10, batch 4)
  for (int64_t t = 1; t <= 200; ++t) {
    std::string error;
    ASSERT_TRUE(loop->add(f.view(), &error)) << error;
    while (loop->updateDue()) loop->update();
    const int64_t want =
        t < starts ? 0 : static_cast<int64_t>(std::ceil(ratio * (t - starts + 1) - 1e-9));
    ASSERT_EQ(loop->learner().updates(), want) << "after " << t << " transitions";
  }
  EXPECT_NEAR(loop->stats().updateToData, ratio, 0.01 * ratio + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Ratios, Ratio, ::testing::Values(0.25, 0.5, 1.0, 2.0, 3.0));

TEST(LearnerLoop, AllowanceIsLearningStartsPlusUpdatesOverRatioPlusSlack) {
  auto loop = make(small(0.5));
  Feed f;
  EXPECT_EQ(loop->allowedTransitions(), 10u + 0u + 3u);
  for (int i = 0; i < 30; ++i) {
    loop->add(f.view(), nullptr);
    while (loop->updateDue()) loop->update();
  }
  const int64_t u = loop->learner().updates();
  EXPECT_EQ(loop->allowedTransitions(), static_cast<uint64_t>(10 + u / 0.5 + 3));
  Settings none = small(0);
  EXPECT_EQ(make(none)->allowedTransitions(), std::numeric_limits<uint64_t>::max());
}

// An agent that stops at the allowance while the learner lags cannot push the learner further
// below its ratio than utd_slack transitions' worth of updates; with a larger slack it runs
// further ahead, by the difference.
TEST(LearnerLoop, TheSlackBoundsHowFarTheAgentsRunAhead) {
  int64_t ahead[2] = {0, 0};
  const int64_t slacks[2] = {3, 9};
  for (int k = 0; k < 2; ++k) {
    Settings s = small(1.0);
    s.loop.utdSlack = slacks[k];
    auto loop = make(s);
    Feed f;
    for (int round = 0; round < 200; ++round) {
      if (static_cast<uint64_t>(loop->replay().added()) < loop->allowedTransitions()) {
        ASSERT_TRUE(loop->add(f.view(), nullptr));
      }
      if (round % 4 == 0 && loop->updateDue()) loop->update();  // a learner four times too slow
    }
    const LoopStats st = loop->stats();
    ASSERT_EQ(static_cast<uint64_t>(st.transitions), loop->allowedTransitions()) << "not held";
    // Updates short of ratio * (t - learning_starts + 1): the slack's worth, plus one.
    const double owed = 1.0 * (st.transitions - st.learningStarts + 1) - st.updates;
    EXPECT_GE(owed, slacks[k]);
    EXPECT_LE(owed, slacks[k] + 1);
    ahead[k] = st.transitions - st.updates;
  }
  EXPECT_EQ(ahead[1] - ahead[0], slacks[1] - slacks[0]);
}

TEST(LearnerLoop, RefusesBadTransitionsAndStoresNothing) {
  auto loop = make(small());
  Feed f;
  std::string error;
  TransitionView t = f.view(std::nan(""));
  EXPECT_FALSE(loop->add(t, &error));
  EXPECT_NE(error.find("reward"), std::string::npos) << error;
  t = f.view(1e300);  // finite as a double, not as the buffer's float
  EXPECT_FALSE(loop->add(t, &error));
  t = f.view();
  t.obsSize = 3;
  EXPECT_FALSE(loop->add(t, &error));
  EXPECT_NE(error.find("observation"), std::string::npos) << error;
  t = f.view();
  t.actionSize = size_t(1) << 40;
  EXPECT_FALSE(loop->add(t, &error));
  f.next[2] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(loop->add(f.view(), &error));
  EXPECT_NE(error.find("next observation[2]"), std::string::npos) << error;
  EXPECT_EQ(loop->stats().refused, 5);
  EXPECT_EQ(loop->stats().transitions, 0);
}

TEST(LearnerLoop, AgentSeqNeverGoesBackAndEpisodesAreCounted) {
  auto loop = make(small());
  Feed f;
  loop->add(f.view(2.0), nullptr);
  loop->add(f.view(3.0, /*terminal=*/true), nullptr);
  Feed old;  // a replayed bag: the same agent name, old sequence numbers
  old.seq = 0;
  loop->add(old.view(1.0), nullptr);
  EXPECT_EQ(loop->agents().at("/actor_0").lastSeq, 2u);
  EXPECT_EQ(loop->agents().at("/actor_0").accepted, 3u);
  EXPECT_EQ(loop->stats().episodes, 1);
  EXPECT_DOUBLE_EQ(loop->stats().recentReturn, 5.0);
}

TEST(LearnerLoop, AnEpisodeCutOffByASimulatorRestartIsNotAddedToTheNext) {
  auto loop = make(small());
  Feed f;
  TransitionView t = f.view(1.0);
  t.step = 1;
  loop->add(t, nullptr);
  t = f.view(1.0);
  t.step = 2;
  loop->add(t, nullptr);                        // the simulator dies here, mid-episode
  for (uint32_t step = 1; step <= 3; ++step) {  // the new simulator's first episode
    t = f.view(10.0, /*terminal=*/step == 3);
    t.step = step;
    t.episode = 0;
    loop->add(t, nullptr);
  }
  EXPECT_EQ(loop->stats().episodes, 1);
  EXPECT_DOUBLE_EQ(loop->stats().recentReturn, 30.0);
}

// A loop started at time 0 that has taken 16 transitions and made the updates due.
std::unique_ptr<LearnerLoop> startedAndFed(const Settings& s, Feed* f) {
  auto loop = make(s);
  loop->startClock(0);
  for (int i = 0; i < 16; ++i) {
    loop->add(f->view(), nullptr);
    while (loop->updateDue()) loop->update();
  }
  return loop;
}

TEST(LearnerLoop, TheFirstSaveOfAProcessComesSoonThenEveryPeriod) {
  Settings s = small();
  s.loop.checkpoint = ::testing::TempDir() + "/e2dc_loop_first_test.ckpt";
  s.loop.overwrite = true;  // the previous run's
  s.loop.checkpointPeriod = 100;
  s.loop.checkpointFirst = 10;
  s.loop.launchId = "run_host_12_34";
  auto idle = make(s);
  idle->startClock(0);
  EXPECT_FALSE(idle->checkpointDue(50));  // nothing to save before the first update
  Feed f;
  auto loop = startedAndFed(s, &f);
  EXPECT_FALSE(loop->checkpointDue(9));
  EXPECT_TRUE(loop->checkpointDue(50));  // learning started after checkpoint_first: at once
  std::string error;
  ASSERT_TRUE(loop->saveCheckpoint({}, 50, &error)) << error;
  CheckpointSummary summary;  // the launch that wrote it, for a respawned learner to find
  ASSERT_TRUE(readCheckpointSummary(s.loop.checkpoint + ".yaml", &summary, &error)) << error;
  EXPECT_EQ(summary.launchId, "run_host_12_34");
  EXPECT_EQ(summary.updates, loop->learner().updates());
  EXPECT_EQ(summary.transitions, 16);
  loop->add(f.view(), nullptr);
  loop->update();
  EXPECT_FALSE(loop->checkpointDue(140));
  EXPECT_TRUE(loop->checkpointDue(150));
  // checkpoint_first 0: the first save after a full period.
  s.loop.checkpointFirst = 0;
  Feed g;
  auto plain = startedAndFed(s, &g);
  EXPECT_FALSE(plain->checkpointDue(50));
  EXPECT_TRUE(plain->checkpointDue(100));
  // Without saves by time (checkpoint_period 0), none by checkpoint_first either.
  s.loop.checkpointFirst = 10;
  s.loop.checkpointPeriod = 0;
  Feed h;
  EXPECT_FALSE(startedAndFed(s, &h)->checkpointDue(1e9));
}

TEST(LearnerLoop, CheckpointsByCountAndByTime) {
  Settings s = small();
  s.loop.checkpoint = ::testing::TempDir() + "/e2dc_loop_test.ckpt";
  s.loop.overwrite = true;  // the previous run's
  s.loop.checkpointEveryUpdates = 7;
  s.loop.checkpointPeriod = 100;
  auto loop = make(s);
  loop->startClock(0);
  Feed f;
  EXPECT_FALSE(loop->checkpointDue(1e9));  // nothing to save before the first update
  for (int i = 0; i < 16; ++i) {
    loop->add(f.view(), nullptr);
    while (loop->updateDue()) loop->update();
  }
  ASSERT_EQ(loop->learner().updates(), 7);
  EXPECT_TRUE(loop->checkpointDue(1));
  std::string error;
  ASSERT_TRUE(loop->saveCheckpoint({'x'}, 1, &error)) << error;
  EXPECT_FALSE(loop->checkpointDue(2));
  loop->add(f.view(), nullptr);
  loop->update();
  EXPECT_FALSE(loop->checkpointDue(100));  // 99 s since the last one
  EXPECT_TRUE(loop->checkpointDue(101.5));
  for (const char* ext : {"", ".weights", ".yaml"}) {
    std::FILE* fp = std::fopen((s.loop.checkpoint + ext).c_str(), "rb");
    EXPECT_TRUE(fp) << ext;
    if (fp) std::fclose(fp);
  }
}

TEST(LearnerLoop, ResumesCountersAndPushesAtOnce) {
  Settings s = small();
  s.loop.checkpoint = ::testing::TempDir() + "/e2dc_loop_resume.ckpt";
  s.loop.overwrite = true;  // the previous run's
  auto loop = make(s);
  Feed f;
  for (int i = 0; i < 20; ++i) {
    loop->add(f.view(1.0, i % 5 == 4), nullptr);
    while (loop->updateDue()) loop->update();
  }
  TransitionView bad = f.view(std::nan(""));
  loop->add(bad, nullptr);
  std::string error;
  ASSERT_TRUE(loop->saveCheckpoint({'a', 'b'}, 0, &error)) << error;
  const LoopStats before = loop->stats();

  s.loop.resume = true;
  std::vector<char> extra;
  auto again = LearnerLoop::create(s, &extra, &error);
  ASSERT_TRUE(again) << error;
  const LoopStats after = again->stats();
  EXPECT_EQ(extra, std::vector<char>({'a', 'b'}));
  EXPECT_EQ(after.updates, before.updates);
  EXPECT_EQ(after.transitions, before.transitions);
  EXPECT_EQ(after.refused, 1);
  EXPECT_EQ(after.episodes, 4);
  EXPECT_TRUE(after.resumed);
  EXPECT_EQ(after.resumedUpdates, before.updates);
  EXPECT_TRUE(again->pushDue());
  again->markPushed();
  EXPECT_FALSE(again->pushDue());
  // The schedule continues where it was: no burst of catch-up updates.
  EXPECT_FALSE(again->updateDue());
}

TEST(LearnerLoop, AgentsThatJoinAreNamedOnce) {
  auto loop = make(small());
  Feed a, b;
  b.agent = "/actor_1";
  loop->add(a.view(), nullptr);
  loop->add(a.view(), nullptr);
  TransitionView refused = b.view(std::nan(""));
  loop->add(refused, nullptr);  // refused: not an agent, not joined
  EXPECT_EQ(loop->takeJoined(), std::vector<std::string>({"/actor_0"}));
  EXPECT_TRUE(loop->takeJoined().empty());
  loop->add(b.view(), nullptr);
  EXPECT_EQ(loop->takeJoined(), std::vector<std::string>({"/actor_1"}));
}

TEST(LearnerLoop, PushEveryUpdates) {
  auto loop = make(small(2.0));
  Feed f;
  int pushes = 0;
  for (int i = 0; i < 40; ++i) {
    loop->add(f.view(), nullptr);
    while (loop->updateDue()) {
      loop->update();
      if (loop->pushDue()) {
        loop->markPushed();
        ++pushes;
      }
    }
  }
  EXPECT_EQ(pushes, static_cast<int>(loop->learner().updates() / 5));
}

// Nobody is pushed to before the first update (the first push reaches the agents that joined
// meanwhile); then every agent on each push_every, and between pushes an agent that just joined.
TEST(LearnerLoop, PushTargetsAreEveryAgentOnAPushElseTheJoined) {
  auto loop = make(small());
  Feed a, b;
  b.agent = "/actor_1";
  loop->add(a.view(), nullptr);
  EXPECT_TRUE(loop->pushTargets().empty()) << "no update yet";
  for (int i = 0; i < 100 && loop->learner().updates() == 0; ++i) {
    loop->add(a.view(), nullptr);
    while (loop->updateDue()) loop->update();
  }
  ASSERT_GT(loop->learner().updates(), 0);
  ASSERT_FALSE(loop->pushDue());
  EXPECT_TRUE(loop->pushTargets().empty());
  loop->add(b.view(), nullptr);
  EXPECT_EQ(loop->pushTargets(), std::vector<std::string>({"/actor_1"})) << "it just joined";
  EXPECT_TRUE(loop->pushTargets().empty()) << "named once";
  for (int i = 0; i < 100 && !loop->pushDue(); ++i) {
    loop->add((i % 2 ? a : b).view(), nullptr);
    while (loop->updateDue()) loop->update();
  }
  ASSERT_TRUE(loop->pushDue());
  EXPECT_EQ(loop->pushTargets(), std::vector<std::string>({"/actor_0", "/actor_1"}));
  EXPECT_FALSE(loop->pushDue()) << "the push was marked";
}

}  // namespace
}  // namespace train
}  // namespace e2dc

namespace e2dc {
namespace train {
namespace {

// Feeds one transition from `f` if its agent's share allows it (as an honest, throttled agent
// does) or always (a flooder); runs the due updates. Returns whether it was accepted.
bool offer(LearnerLoop* loop, Feed* f, bool honest, double now = 0) {
  loop->tick(now);
  auto it = loop->agents().find(f->agent);
  if (honest && it != loop->agents().end() && f->seq >= loop->agentAllowed(f->agent)) return false;
  TransitionView t = f->view();
  t.now = now;
  const bool ok = loop->add(t, nullptr);
  if (!ok) --f->seq;  // a refused transition is not counted by the agent's learner
  while (loop->updateDue()) loop->update();
  return ok;
}

// A flood from a fake agent: the ratio holds and the real agent keeps its share.
TEST(FairShare, AFloodCannotDiluteTheBufferOrStarveTheRealAgent) {
  Settings s = small(1.0);
  s.loop.utdSlack = 10;
  auto loop = make(s);
  Feed real, fake;
  real.agent = "/actor_0";
  fake.agent = "/flood";
  int realAccepted = 0, fakeAccepted = 0;
  for (int round = 0; round < 2000; ++round) {
    realAccepted += offer(loop.get(), &real, true);
    for (int k = 0; k < 20; ++k) fakeAccepted += offer(loop.get(), &fake, false);
  }
  const LoopStats st = loop->stats();
  EXPECT_NEAR(st.updateToData, 1.0, 0.1);
  EXPECT_GT(realAccepted, 1900) << "the real agent was starved";
  EXPECT_LT(fakeAccepted, realAccepted + 100) << "the flood took more than its share";
  EXPECT_GT(st.overShare, 30000);
  EXPECT_LE(fakeAccepted - realAccepted, s.loop.shareSlack);
}

TEST(FairShare, AllowancesInOnePassEqualEachAgentsOwn) {
  auto loop = make(small(1.0));
  Feed a, b, c;
  a.agent = "/a";
  b.agent = "/b";
  c.agent = "/c";
  for (int i = 0; i < 60; ++i) {
    offer(loop.get(), &a, false, 0.001 * i);
    if (i % 2 == 0) offer(loop.get(), &b, false, 0.001 * i);
    if (i % 3 == 0) offer(loop.get(), &c, false, 0.001 * i);
  }
  loop->addKnownAgent("/silent", -10.0);  // not live: counts for nobody's limit
  std::vector<uint64_t> all;
  loop->agentAllowances(&all);
  ASSERT_EQ(all.size(), loop->agents().size());
  size_t i = 0;
  for (const auto& kv : loop->agents())
    EXPECT_EQ(all[i++], loop->agentAllowed(kv.first)) << kv.first;
  EXPECT_LT(loop->agentAllowed("/a"), loop->agentAllowed("/c"));  // /a is furthest ahead
}

TEST(FairShare, AnIdleAgentsShareGoesToTheOthers) {
  Settings s = small(1.0);
  s.learnerNode.agents = "";
  auto loop = make(s);
  loop->addKnownAgent("/idle", 0);
  Feed busy;
  int accepted = 0;
  for (int i = 0; i < 500; ++i) accepted += offer(loop.get(), &busy, true, 0.01 * i);
  EXPECT_GT(accepted, 480);
  EXPECT_NEAR(loop->stats().updateToData, 1.0, 0.05);
}

TEST(FairShare, OffTheGlobalAllowanceAlone) {
  Settings s = small(1.0);
  s.loop.fairShare = false;
  auto loop = make(s);
  Feed f;
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(offer(loop.get(), &f, false));
  EXPECT_EQ(loop->agentAllowed(f.agent), std::numeric_limits<uint64_t>::max());
}

// 300 bogus names: a refused transition registers no agent, and at most max_agents are kept.
TEST(KnownAgents, RefusedTransitionsRegisterNobodyAndTheNumberIsCapped) {
  Settings s = small(1.0);
  s.loop.maxAgents = 4;
  auto loop = make(s);
  std::string error;
  for (int i = 0; i < 300; ++i) {
    Feed f;
    f.agent = "/bogus_" + std::to_string(i);
    TransitionView t = f.view(std::nan(""));
    EXPECT_FALSE(loop->add(t, nullptr));
  }
  EXPECT_TRUE(loop->agents().empty());
  for (int i = 0; i < 6; ++i) {
    Feed f;
    f.agent = "/a" + std::to_string(i);
    const bool ok = loop->add(f.view(), &error);
    EXPECT_EQ(ok, i < 4) << i;
  }
  EXPECT_NE(error.find("max_agents"), std::string::npos) << error;
  EXPECT_EQ(loop->agents().size(), 4u);
}

TEST(KnownAgents, SilentAgentsAreForgottenConfiguredOnesKept) {
  Settings s = small(1.0);
  s.loop.agentTimeout = 30;
  auto loop = make(s);
  loop->addKnownAgent("/configured", 0);
  Feed a;
  TransitionView t = a.view();
  t.now = 10;
  ASSERT_TRUE(loop->add(t, nullptr));
  EXPECT_TRUE(loop->forgetSilent(35).empty());
  const std::vector<std::string> gone = loop->forgetSilent(41);
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0], "/actor_0");
  EXPECT_EQ(loop->agents().count("/configured"), 1u);
}

}  // namespace
}  // namespace train
}  // namespace e2dc
