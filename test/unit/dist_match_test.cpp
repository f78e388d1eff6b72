#include "e2dc/train/dist_match.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/actor.h"

namespace e2dc {
namespace train {
namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/e2dc_dist_match_test_" + name;
}

TEST(SummarizeMatch, HandComputed) {
  DistMatchResult m;
  m.returns = {2.0, 0.0, 1.0};
  m.quantiles = {0.0, 2.0};
  summarizeMatch(&m);
  EXPECT_NEAR(m.w1, 1.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(m.rolloutMean, 1.0);
  EXPECT_DOUBLE_EQ(m.criticMean, 1.0);
  EXPECT_DOUBLE_EQ(m.rolloutStd, std::sqrt(2.0 / 3.0));
  EXPECT_DOUBLE_EQ(m.criticStd, 1.0);
}

TEST(RolloutSeed, DistinctPerRolloutAndSeed) {
  EXPECT_NE(rolloutSeed(0, 0), rolloutSeed(0, 1));
  EXPECT_NE(rolloutSeed(0, 1), rolloutSeed(1, 0));
  EXPECT_EQ(rolloutSeed(7, 3), rolloutSeed(7, 3));
}

// scripts/plot_dist_match.py draws the tool's CSV headless into a PNG.
TEST(PlotScript, DrawsThePng) {
  DistMatchResult m;
  m.returns = {1.0, 2.0, 2.5, 3.0};
  m.lengths = {10, 20, 25, 30};
  m.fractions = {0.25, 0.75};
  m.quantiles = {1.5, 2.5};
  summarizeMatch(&m);
  const std::string csv = tempPath("plot.csv"), png = tempPath("plot.png");
  std::string error;
  ASSERT_TRUE(writeMatchCsv(csv, m, "task=test", &error)) << error;
  std::remove(png.c_str());
  const std::string cmd = std::string("/usr/bin/python3 ") + E2DC_SOURCE_DIR +
                          "/scripts/plot_dist_match.py " + csv + " " + png;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

// docs/training.md's cart-pole settings (small networks, e2dc), but with gamma 0.95 and soft_tau
// 0.02: with gamma 0.99 and soft_tau 0.005 the policy solves the task (8000 steps) long before the
// critic's value at the start state has caught up (measured: critic mean 27 against rollout
// returns of 100 at 8000 steps, 82 at 40000 steps), and 40000 steps do not fit this test's time.
TrainerConfig cartPoleConfig() {
  TrainerConfig c;
  std::string error;
  EXPECT_TRUE(settingsFrom({{"variant", "e2dc"}}, kTrainer, &c, &error)) << error;
  c.learner.hidden = 32;
  c.learner.embedDim = 16;
  c.learner.batchSize = 64;
  c.learner.numQuantiles = 8;
  c.learner.targetQuantiles = 4;
  c.learner.targetActions = 2;
  c.learner.gamma = 0.95;
  c.learner.softTau = 0.02;
  c.actor.candidates = 8;
  c.actor.lambda = 1;
  c.loop.warmupSteps = 1000;
  c.learner.threads = 1;  // one thread: the same bits on any machine
  c.run.steps = 30000;    // with the references' alpha from 1, seed 0 solves at 15000 steps
  c.run.evalEvery = 1000;
  c.run.evalEpisodes = 5;
  c.run.logEvery = 0;
  c.run.stopReturn = 950;
  return c;
}

// Trains the cart-pole once for the suite and keeps the checkpoint.
class TrainedCartPole : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    TrainerConfig c = cartPoleConfig();
    c.loop.checkpoint = tempPath("cartpole.ckpt");
    c.loop.overwrite = true;  // the previous run's
    std::string error;
    auto t0 = std::chrono::steady_clock::now();
    auto trainer = Trainer::create(c, &error);
    ASSERT_TRUE(trainer) << error;
    ASSERT_TRUE(trainer->run(nullptr, &error)) << error;
    bestEval_ = trainer->evaluations().empty() ? 0 : trainer->evaluations().back().mean;
    trainedSteps_ = trainer->progress().steps;
    std::printf("trained %lld steps in %.1f s, last evaluation %.1f\n",
                static_cast<long long>(trainedSteps_),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                bestEval_);
  }

  static double bestEval_;
  static int64_t trainedSteps_;
};
double TrainedCartPole::bestEval_ = 0;
int64_t TrainedCartPole::trainedSteps_ = 0;

// A solved cart-pole (deterministic evaluation >= 950 of 1000) earns reward 1 per step for nearly
// all of its 1000 steps, so its discounted return is near 1/(1 - 0.95) = 20. The critic, trained
// on the soft targets of those transitions (and the min of two critics, which errs low), must put
// its quantiles in the same ballpark: W1, which bounds the difference of the means, below a fifth
// of the rollouts' mean (measured: W1 0.75 against a mean of 20.0 with 100 rollouts, trained
// 14000 steps with alpha from 1 on oneDNN; 1.7 at 6000 steps when alpha started at 0.2).
TEST_F(TrainedCartPole, CriticMatchesRolloutReturns) {
  ASSERT_GE(bestEval_, 950.0) << "the cart-pole did not solve within " << trainedSteps_
                              << " steps; the comparison below assumes a solved task";
  std::string error;
  auto trainer = loadTrainedCheckpoint(cartPoleConfig(), tempPath("cartpole.ckpt"), &error);
  ASSERT_TRUE(trainer) << error;
  DistMatchOptions opt;
  opt.rollouts = 100;
  opt.startSeed = 4;
  int calls = 0, last = 0;
  DistMatchResult m;
  ASSERT_TRUE(matchDistribution(
      trainer->config(), trainer->learner(), opt,
      [&](int done, int total) {
        EXPECT_EQ(total, 100);
        EXPECT_GT(done, last);
        last = done;
        ++calls;
      },
      &m, &error))
      << error;
  EXPECT_EQ(calls, 10);
  EXPECT_EQ(last, 100);
  ASSERT_EQ(m.returns.size(), 100u);
  ASSERT_EQ(m.quantiles.size(), 8u);
  const double bound = (1 - std::pow(0.95, 1000)) / 0.05;
  for (size_t r = 0; r < m.returns.size(); ++r) {
    EXPECT_GT(m.returns[r], 0.0);
    EXPECT_LE(m.returns[r], bound + 1e-9);
    EXPECT_GE(m.lengths[r], 1);
    EXPECT_LE(m.lengths[r], 1000);
  }
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(m.fractions[i], (i + 0.5) / 8);
    if (i > 0) {
      EXPECT_LE(m.quantiles[i - 1], m.quantiles[i]);
    }
  }
  std::printf("W1 %.3f | rollouts mean %.3f std %.3f (R 100) | critic mean %.3f std %.3f (N 8)\n",
              m.w1, m.rolloutMean, m.rolloutStd, m.criticMean, m.criticStd);
  ASSERT_TRUE(std::isfinite(m.w1));
  EXPECT_GT(m.rolloutMean, 0.9 * bound);  // the stochastic policy keeps the pole up too
  EXPECT_LT(m.w1, 0.2 * m.rolloutMean);
  EXPECT_LE(std::fabs(m.criticMean - m.rolloutMean), m.w1 + 1e-9);

  // More critic fractions: still sorted midpoints, and the CSV holds every row.
  opt.criticQuantiles = 32;
  opt.rollouts = 10;
  ASSERT_TRUE(matchDistribution(trainer->config(), trainer->learner(), opt, nullptr, &m, &error))
      << error;
  ASSERT_EQ(m.quantiles.size(), 32u);
  const std::string csv = tempPath("match.csv");
  ASSERT_TRUE(writeMatchCsv(csv, m, "test", &error)) << error;
  std::ifstream in(csv);
  std::string line;
  int rollouts = 0, critics = 0;
  while (std::getline(in, line)) {
    rollouts += line.rfind("rollout,", 0) == 0;
    critics += line.rfind("critic,", 0) == 0;
  }
  EXPECT_EQ(rollouts, 10);
  EXPECT_EQ(critics, 32);
}

// The critic's side is what the actor's per-action summary shows for tanh(mu) at the start state.
TEST_F(TrainedCartPole, CriticQuantilesAreTheActorsSummary) {
  std::string error;
  auto trainer = loadTrainedCheckpoint(cartPoleConfig(), tempPath("cartpole.ckpt"), &error);
  ASSERT_TRUE(trainer) << error;
  DistMatchOptions opt;
  opt.rollouts = 1;
  opt.startSeed = 9;
  opt.criticQuantiles = 16;
  DistMatchResult m;
  ASSERT_TRUE(matchDistribution(trainer->config(), trainer->learner(), opt, nullptr, &m, &error));
  rl::ActorConfig ac = trainer->config().actor;
  ac.numQuantiles = 16;
  rl::Actor actor(trainer->learner().config(), ac);
  actor.syncFrom(trainer->learner());
  std::vector<float> obs(m.startObs.begin(), m.startObs.end());
  const rl::Decision& d = actor.actDeterministic(obs.data());
  ASSERT_EQ(d.quantiles, 16);
  EXPECT_EQ(m.firstAction[0], static_cast<double>(d.action()[0]));
  for (int i = 0; i < 16; ++i)
    EXPECT_NEAR(m.quantiles[i], d.values[i], 1e-5 * std::fabs(d.values[i])) << "quantile " << i;
}

// Rollout r draws from its own generator, so the returns do not depend on the thread count. Soft
// returns carry each rollout's log-probabilities, so they differ from rollout to rollout.
TEST_F(TrainedCartPole, ReturnsDoNotDependOnThreads) {
  std::string error;
  auto trainer = loadTrainedCheckpoint(cartPoleConfig(), tempPath("cartpole.ckpt"), &error);
  ASSERT_TRUE(trainer) << error;
  DistMatchOptions opt;
  opt.rollouts = 12;
  opt.soft = true;
  opt.sampleFirstAction = true;
  DistMatchResult one, three;
  opt.threads = 1;
  ASSERT_TRUE(matchDistribution(trainer->config(), trainer->learner(), opt, nullptr, &one, &error));
  opt.threads = 3;
  ASSERT_TRUE(
      matchDistribution(trainer->config(), trainer->learner(), opt, nullptr, &three, &error));
  EXPECT_EQ(one.returns, three.returns);
  EXPECT_EQ(one.lengths, three.lengths);
  EXPECT_EQ(one.firstAction, three.firstAction);
  EXPECT_NE(one.returns[0], one.returns[1]);
  opt.seed = 1;
  DistMatchResult other;
  ASSERT_TRUE(
      matchDistribution(trainer->config(), trainer->learner(), opt, nullptr, &other, &error));
  EXPECT_NE(one.returns, other.returns);
}

TEST_F(TrainedCartPole, RefusesAMismatchedConfiguration) {
  std::string error;
  TrainerConfig c = cartPoleConfig();
  c.learner.hidden = 64;
  EXPECT_FALSE(loadTrainedCheckpoint(c, tempPath("cartpole.ckpt"), &error));
  EXPECT_NE(error.find("hidden"), std::string::npos) << error;
  c = cartPoleConfig();
  ASSERT_TRUE(settingsFrom({{"variant", "iqn"}}, kTrainer, &c, &error));
  EXPECT_FALSE(loadTrainedCheckpoint(c, tempPath("cartpole.ckpt"), &error));
  EXPECT_NE(error.find("variant"), std::string::npos) << error;
  c = cartPoleConfig();
  c.task.task = "hopper";
  EXPECT_FALSE(loadTrainedCheckpoint(c, tempPath("cartpole.ckpt"), &error));
  EXPECT_NE(error.find("obs_dim"), std::string::npos) << error;
  // The replay buffer is sized by the file, not by replay_capacity (1e6 by default), and holds
  // every transition of the run.
  auto trainer = loadTrainedCheckpoint(cartPoleConfig(), tempPath("cartpole.ckpt"), &error);
  ASSERT_TRUE(trainer) << error;
  std::ifstream file(tempPath("cartpole.ckpt"), std::ios::binary | std::ios::ate);
  EXPECT_LE(trainer->replay().capacity(), static_cast<int64_t>(file.tellg()) / (4 * 11) + 1);
  EXPECT_EQ(trainer->replay().size(), trainedSteps_);
  EXPECT_FALSE(loadTrainedCheckpoint(cartPoleConfig(), tempPath("missing.ckpt"), &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
}

TEST(DistMatch, RefusesAScalarCritic) {
  TrainerConfig c;
  std::string error;
  ASSERT_TRUE(settingsFrom({{"variant", "sac"}}, kTrainer, &c, &error)) << error;
  c.learner.hidden = 8;
  c.learner.batchSize = 4;
  c.run.steps = 0;
  c.run.logEvery = 0;
  c.loop.checkpoint = tempPath("sac.ckpt");
  c.loop.overwrite = true;
  auto t = Trainer::create(c, &error);
  ASSERT_TRUE(t) << error;
  ASSERT_TRUE(t->run(nullptr, &error)) << error;
  EXPECT_FALSE(loadTrainedCheckpoint(c, c.loop.checkpoint, &error));
  EXPECT_NE(error.find("scalar"), std::string::npos) << error;
}

}  // namespace
}  // namespace train
}  // namespace e2dc
