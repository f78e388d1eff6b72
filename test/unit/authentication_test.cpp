// Tests of the authenticated paths without a ROS master: an agent takes weights only with the
// key's MAC, orders versions per learner run (a resumed or fresh learner is not locked out, a
// replay or a version of 2^64-1 gains nothing), and the learner takes only signed transitions,
// through the nodes' own message conversions (src/nodes/conversions.h): the message the agent
// node publishes and signs is the one the learner node converts and checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "conversions.h"
#include "e2dc/rl/signing.h"
#include "e2dc/train/agent_loop.h"
#include "e2dc/train/learner_loop.h"

namespace e2dc {
namespace train {
namespace {

Settings small() {
  Settings s;
  std::string error;
  EXPECT_TRUE(settingsFrom({{"variant", "e2dc"},
                            {"task", "cartpole"},
                            {"hidden", "8"},
                            {"embed_dim", "4"},
                            {"batch_size", "4"},
                            {"num_quantiles", "4"},
                            {"summary_quantiles", "4"},
                            {"target_quantiles", "2"},
                            {"target_actions", "2"},
                            {"ucb_candidates", "3"},
                            {"threads", "1"},
                            {"warmup_steps", "10"},
                            {"replay_capacity", "100"}},
                           kLearnerNode | kAgentNode, &s, &error))
      << error;
  return s;
}

Key key(uint8_t fill) {
  Key k;
  k.bytes.assign(32, fill);
  return k;
}

struct Push {
  rl::WeightSnapshot snap;
  uint64_t run = 0;
  Tag mac{};
};

Push push(LearnerLoop* learner, uint64_t version) {
  Push p;
  p.snap = learner->learner().snapshot();
  p.snap.version = version;
  p.run = learner->runId();
  p.mac = learner->signWeights(p.snap);
  return p;
}

bool offer(AgentLoop* agent, const Push& p, std::string* why) {
  return agent->acceptWeights(p.snap, p.run, p.mac.data(), p.mac.size(), why);
}

TEST(Authentication, RoguePushesAreRefused) {
  const Settings s = small();
  auto learner = LearnerLoop::create(s, nullptr, nullptr);
  learner->setKey(key(7));
  AgentLoop agent(s);
  agent.setKey(key(7));
  std::string why;
  Push good = push(learner.get(), 5);
  ASSERT_TRUE(offer(&agent, good, &why)) << why;
  // The same weights with a huge version, or another run id, or any other key's MAC.
  Push forged = good;
  forged.snap.version = std::numeric_limits<uint64_t>::max();
  EXPECT_FALSE(offer(&agent, forged, &why));
  EXPECT_NE(why.find("not signed"), std::string::npos) << why;
  forged = good;
  forged.run += 1;
  EXPECT_FALSE(offer(&agent, forged, &why));
  forged = good;
  forged.snap.data[0] += 1.0f;
  EXPECT_FALSE(offer(&agent, forged, &why));
  auto rogue = LearnerLoop::create(s, nullptr, nullptr);
  rogue->setKey(key(8));
  EXPECT_FALSE(offer(&agent, push(rogue.get(), 1ull << 50), &why));
  EXPECT_FALSE(agent.acceptWeights(good.snap, good.run, nullptr, 0, &why));
  EXPECT_EQ(agent.actor().version(), 5u);
  // A genuine newer push still goes through: the forgeries locked nothing.
  EXPECT_TRUE(offer(&agent, push(learner.get(), 6), &why)) << why;
}

TEST(Authentication, VersionsAreOrderedPerLearnerRun) {
  const Settings s = small();
  auto first = LearnerLoop::create(s, nullptr, nullptr);
  first->setKey(key(1));
  AgentLoop agent(s);
  agent.setKey(key(1));
  std::string why;
  const Push old = push(first.get(), 1000);
  ASSERT_TRUE(offer(&agent, old, &why)) << why;
  EXPECT_FALSE(offer(&agent, old, &why)) << "a replay of the same push";
  EXPECT_NE(why.find("not newer"), std::string::npos) << why;
  // The learner crashed and resumed (or a fresh one started): a lower version, a new run.
  auto resumed = LearnerLoop::create(s, nullptr, nullptr);
  resumed->setKey(key(1));
  ASSERT_NE(resumed->runId(), first->runId());
  ASSERT_TRUE(offer(&agent, push(resumed.get(), 900), &why)) << why;
  EXPECT_EQ(agent.runId(), resumed->runId());
  EXPECT_TRUE(offer(&agent, push(resumed.get(), 901), &why)) << why;
  // A replayed push of the run it left behind is refused, whatever its version.
  EXPECT_FALSE(offer(&agent, push(first.get(), 5000), &why));
  EXPECT_NE(why.find("left behind"), std::string::npos) << why;
  EXPECT_EQ(agent.actor().version(), 901u);
}

TEST(Authentication, WithoutAKeyVersionsStillOrderPerRun) {
  const Settings s = small();
  auto learner = LearnerLoop::create(s, nullptr, nullptr);
  AgentLoop agent(s);
  std::string why;
  EXPECT_FALSE(agent.authenticated());
  EXPECT_TRUE(offer(&agent, push(learner.get(), 3), &why)) << why;
  EXPECT_FALSE(offer(&agent, push(learner.get(), 2), &why));
}

TEST(Authentication, TheLearnerTakesOnlySignedTransitions) {
  const Settings s = small();
  auto learner = LearnerLoop::create(s, nullptr, nullptr);
  learner->setKey(key(3));
  AgentLoop agent(s);
  agent.setKey(key(3));
  LearnerProgress p;
  p.updates = 1;  // no warm-up, no throttle wait
  p.allowed = 1000;
  agent.onProgress(p);
  std::vector<float> o{0.f, 0.1f, 0.f, 0.1f};
  auto observe = [&](uint32_t step) {
    ObservationView v;
    v.step = step;
    o[0] += 0.01f;
    v.obs = o.data();
    v.obsSize = o.size();
    v.reward = 1.0;
    return agent.onObservation(v, nullptr);
  };
  const std::string name = "/actor_0";
  observe(0);
  ASSERT_TRUE(agent.act(true));
  ASSERT_TRUE(observe(1).transition);
  // As agent_node publishes it: the message, signed over the view the learner will take of it.
  Transition m;
  nodes::transitionToMessage(agent.transition(), name, ros::Time(1700000000, 5), &m);
  const Tag mac = agent.signTransition(nodes::messageToTransition(m, 0));
  m.mac.assign(mac.begin(), mac.end());
  // As learner_node takes it.
  const TransitionView t = nodes::messageToTransition(m, 1.0);
  EXPECT_EQ(t.seq, agent.transition().seq);
  EXPECT_EQ(t.stampNs, 1700000000ull * 1000000000ull + 5);
  std::string why;
  EXPECT_TRUE(learner->add(t, &why)) << why;
  // Any field of the message changed after signing, the stamp included, is refused.
  Transition tampered = m;
  tampered.reward = 100;
  EXPECT_FALSE(learner->add(nodes::messageToTransition(tampered, 1.0), &why));
  EXPECT_NE(why.find("not signed"), std::string::npos) << why;
  tampered = m;
  tampered.header.stamp.nsec += 1;
  EXPECT_FALSE(learner->add(nodes::messageToTransition(tampered, 1.0), &why));
  Transition unsigned_ = m;
  unsigned_.mac.clear();
  unsigned_.agent = "/bogus";
  EXPECT_FALSE(learner->add(nodes::messageToTransition(unsigned_, 1.0), &why));
  EXPECT_EQ(learner->agents().count("/bogus"), 0u) << "a refused transition registered an agent";
  EXPECT_EQ(learner->stats().unauthenticated, 3);
  EXPECT_EQ(learner->stats().transitions, 1);
}

}  // namespace
}  // namespace train
}  // namespace e2dc
