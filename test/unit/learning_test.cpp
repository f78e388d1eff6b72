// Learning: e2dc, iqn and sac each solve the cart-pole (deterministic evaluation return >= 950 of
// 1000, mean of 10 episodes) within a stated step budget, with small networks. A run is
// deterministic for its seed on a given machine, so these are not flaky. The budget has a margin:
// with the reference's initialisation and temperature (alpha from 1), one thread, seed 0 solves at
// 20K (sac), 14K (iqn) and 10K (e2dc) steps in float and 19K, 14K and 13K in bfloat16
// (docs/testing.md has the run).
#include <gtest/gtest.h>

#include <string>

#include "e2dc/train/trainer.h"

namespace e2dc {
namespace train {
namespace {

struct Case {
  const char* variant;
  int64_t budget;  // environment steps
  const char* precision = "float";
};

class CartPoleLearning : public ::testing::TestWithParam<Case> {};

TEST_P(CartPoleLearning, SolvesWithinBudget) {
  const Case& k = GetParam();
  TrainerConfig c;
  std::string error;
  ASSERT_TRUE(
      settingsFrom({{"variant", k.variant}, {"precision", k.precision}}, kTrainer, &c, &error))
      << error;
  c.task.task = "cartpole";
  c.learner.hidden = 32;
  c.learner.embedDim = 16;
  c.learner.batchSize = 64;
  c.learner.numQuantiles = 8;
  if (std::string(k.variant) == "iqn") c.learner.targetQuantiles = 8;
  if (std::string(k.variant) == "e2dc") {
    c.learner.targetQuantiles = 4;
    c.learner.targetActions = 2;
    c.actor.candidates = 8;
    c.actor.lambda = 1.0;  // returns here are O(100); the paper's 50 suits returns of O(1000s)
  }
  if (std::string(k.variant) == "sac") {
    // With rlkit's Q-network init (hidden biases 0.1, last layer U(+-3e-3)) and alpha from 1,
    // hidden 64 and 128 do not solve it in 40K steps (evaluations 3-9 at the end, seed 0); the
    // reference's own width, 256, does.
    c.learner.hidden = 256;
    c.learner.batchSize = 256;
  }
  c.learner.seed = 0;
  c.learner.threads = 1;  // the documented results are one thread's
  c.run.steps = k.budget;
  c.loop.warmupSteps = 1000;
  c.run.evalEvery = 1000;
  c.run.evalEpisodes = 10;
  c.run.logEvery = 0;
  c.run.stopReturn = 950;
  auto trainer = Trainer::create(c, &error);
  ASSERT_TRUE(trainer) << error;
  ASSERT_TRUE(trainer->run(nullptr, &error)) << error;
  ASSERT_FALSE(trainer->evaluations().empty());
  const Evaluation& last = trainer->evaluations().back();
  std::string curve;
  for (const auto& e : trainer->evaluations())
    curve += std::to_string(e.steps) + ":" + std::to_string(static_cast<int>(e.mean)) + " ";
  EXPECT_GE(last.mean, 950.0) << k.variant << " did not solve the cart-pole in " << k.budget
                              << " steps; evaluations " << curve;
  RecordProperty("solved_at_steps", std::to_string(last.steps));
  std::printf("%s %s: evaluation %.1f at %lld steps (budget %lld)\n", k.variant, k.precision,
              last.mean, static_cast<long long>(last.steps), static_cast<long long>(k.budget));
}

INSTANTIATE_TEST_SUITE_P(Variants, CartPoleLearning,
                         ::testing::Values(Case{"sac", 40000}, Case{"iqn", 40000},
                                           Case{"e2dc", 40000}, Case{"sac", 40000, "bfloat16"},
                                           Case{"iqn", 40000, "bfloat16"},
                                           Case{"e2dc", 40000, "bfloat16"}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           const std::string p = i.param.precision;
                           return std::string(i.param.variant) + (p == "float" ? "" : "_" + p);
                         });

}  // namespace
}  // namespace train
}  // namespace e2dc
