// Tests of the nodes' message conversions (src/nodes/conversions.h) without a ROS master: a
// transition goes from the agent's record to the message it publishes and on to the view the
// learner takes with every field intact; the sizes the intake checks are the message's; weight
// snapshots survive the SetWeights fields and back, and disagreeing layout arrays are refused.
#include "conversions.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace e2dc {
namespace nodes {
namespace {

train::TransitionRecord record() {
  train::TransitionRecord r;
  r.seq = 12;
  r.episode = 3;
  r.policyVersion = 41;
  r.step = 8;
  r.obs = {0.1f, 0.2f, 0.3f};
  r.action = {-0.5f, 0.25f};
  r.nextObs = {0.4f, 0.5f, 0.6f};
  r.reward = 1.5f;
  r.terminal = true;
  r.truncated = false;
  return r;
}

TEST(Conversions, ATransitionReachesTheLearnerWithEveryField) {
  const train::TransitionRecord r = record();
  Transition m;
  m.mac = {1, 2, 3};
  transitionToMessage(r, "/actor_4", ros::Time(1700000000, 25), &m);
  EXPECT_TRUE(m.mac.empty()) << "the MAC is the signer's to set";
  m.mac = {9, 8};
  const train::TransitionView t = messageToTransition(m, 12.5);
  ASSERT_TRUE(t.agent);
  EXPECT_EQ(*t.agent, "/actor_4");
  EXPECT_EQ(t.seq, r.seq);
  EXPECT_EQ(t.episode, r.episode);
  EXPECT_EQ(t.step, r.step);
  EXPECT_EQ(t.policyVersion, r.policyVersion);
  EXPECT_EQ(std::vector<float>(t.obs, t.obs + t.obsSize), r.obs);
  EXPECT_EQ(std::vector<float>(t.action, t.action + t.actionSize), r.action);
  EXPECT_EQ(std::vector<float>(t.nextObs, t.nextObs + t.nextObsSize), r.nextObs);
  EXPECT_EQ(t.reward, r.reward);
  EXPECT_EQ(t.terminal, r.terminal);
  EXPECT_EQ(t.truncated, r.truncated);
  EXPECT_EQ(t.stampNs, 1700000000ull * 1000000000ull + 25);
  EXPECT_EQ(t.now, 12.5);
  EXPECT_EQ(std::vector<uint8_t>(t.mac, t.mac + t.macSize), m.mac);
  // The flags each way round.
  train::TransitionRecord cut = r;
  cut.terminal = false;
  cut.truncated = true;
  transitionToMessage(cut, "/a", ros::Time(1, 0), &m);
  const train::TransitionView c = messageToTransition(m, 0);
  EXPECT_FALSE(c.terminal);
  EXPECT_TRUE(c.truncated);
}

TEST(Conversions, SizesAreTheMessages) {
  Transition m;
  transitionToMessage(record(), "/actor_4", ros::Time(1, 0), &m);
  m.mac.assign(32, 0);
  const train::TransitionSizes s = sizesOf(m);
  EXPECT_EQ(s.obs, 3u);
  EXPECT_EQ(s.action, 2u);
  EXPECT_EQ(s.nextObs, 3u);
  EXPECT_EQ(s.agent, 8u);
  EXPECT_EQ(s.mac, 32u);
  m.next_observation.resize(1000);
  EXPECT_TRUE(train::oversized(sizesOf(m), 3, 2));
}

TEST(Conversions, WeightSnapshotsRoundTripAndBadLayoutsAreRefused) {
  rl::WeightSnapshot snap;
  snap.version = 77;
  snap.layout = {{"policy/l1.weight", 2, 3, 0}, {"policy/l1.bias", 2, 1, 6}};
  snap.data = {1, 2, 3, 4, 5, 6, 7, 8};
  SetWeights::Request req;
  snapshotToRequest(snap, &req);
  EXPECT_EQ(req.version, 77u);
  rl::WeightSnapshot back;
  std::string error;
  ASSERT_TRUE(requestToSnapshot(req, &back, &error)) << error;
  EXPECT_EQ(back.version, snap.version);
  EXPECT_EQ(back.data, snap.data);
  ASSERT_EQ(back.layout.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.layout[i].name, snap.layout[i].name);
    EXPECT_EQ(back.layout[i].rows, snap.layout[i].rows);
    EXPECT_EQ(back.layout[i].cols, snap.layout[i].cols);
    EXPECT_EQ(back.layout[i].offset, snap.layout[i].offset);
  }
  req.cols.pop_back();
  EXPECT_FALSE(requestToSnapshot(req, &back, &error));
  EXPECT_NE(error.find("layout arrays disagree: 2 names, 2 rows, 1 cols, 2 offsets"),
            std::string::npos)
      << error;
}

}  // namespace
}  // namespace nodes
}  // namespace e2dc
