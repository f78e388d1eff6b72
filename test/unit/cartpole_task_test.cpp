#include "e2dc/sim/cartpole_task.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace e2dc {
namespace sim {
namespace {

std::unique_ptr<Task> makeCartPole() {
  std::string error;
  auto task = makeTask("cartpole", "", &error);
  EXPECT_TRUE(task) << error;
  return task;
}

TEST(CartPoleTask, DimensionsAndTimestep) {
  auto task = makeCartPole();
  ASSERT_TRUE(task);
  const auto* mujoco = dynamic_cast<const MujocoTask*>(task.get());
  ASSERT_TRUE(mujoco);
  const MujocoSpec& s = mujoco->mujocoSpec();
  EXPECT_EQ(s.rewardTerms, std::vector<std::string>{"healthy"});
  EXPECT_EQ(s.nq, 2);
  EXPECT_EQ(s.nv, 2);
  EXPECT_EQ(s.nu, 1);
  EXPECT_EQ(s.obsDim, 4);
  EXPECT_EQ(s.actDim, 1);
  EXPECT_DOUBLE_EQ(s.timestep, 0.02);
  EXPECT_EQ(s.frameSkip, 2);
  EXPECT_DOUBLE_EQ(s.dt, 0.04);
  EXPECT_EQ(s.maxSteps, 1000);
}

TEST(CartPoleTask, ResetNoiseInBounds) {
  auto task = makeCartPole();
  ASSERT_TRUE(task);
  Rng rng(3);
  double obs[4];
  for (int ep = 0; ep < 200; ++ep) {
    task->reset(rng, obs);
    for (double v : obs) EXPECT_LE(std::fabs(v), CartPoleTask::kResetNoise);
  }
}

TEST(CartPoleTask, TerminatesPastAngleLimitAndRewardsOne) {
  auto task = makeCartPole();
  ASSERT_TRUE(task);
  Rng rng(1);
  double obs[4];
  task->reset(rng, obs);
  const double push[1] = {1.0};
  StepResult r;
  std::string error;
  int steps = 0;
  bool terminated = false;
  while (!terminated && steps < 1000) {
    ASSERT_TRUE(task->step(push, 1, obs, &r, &error)) << error;
    ++steps;
    EXPECT_DOUBLE_EQ(r.reward, 1.0);
    terminated = r.terminated;
    EXPECT_EQ(terminated, std::fabs(obs[1]) > CartPoleTask::kMaxAngle);
  }
  EXPECT_TRUE(terminated) << "a constant push must topple the pole";
  EXPECT_LT(steps, 100);
}

TEST(CartPoleTask, RefusesBadActions) {
  auto task = makeCartPole();
  ASSERT_TRUE(task);
  Rng rng(1);
  double obs[4];
  task->reset(rng, obs);
  StepResult r;
  std::string error;
  const double two[2] = {0.0, 0.0};
  EXPECT_FALSE(task->step(two, 2, obs, &r, &error));
  EXPECT_NE(error.find("2 values"), std::string::npos) << error;
  const double nan[1] = {std::nan("")};
  EXPECT_FALSE(task->step(nan, 1, obs, &r, &error));
  EXPECT_NE(error.find("not finite"), std::string::npos) << error;
  EXPECT_EQ(task->episodeStep(), 0);
}

TEST(CartPoleTask, TruncatesAtTimeLimitAndStateRoundTrips) {
  auto task = makeCartPole();
  ASSERT_TRUE(task);
  Rng rng(2);
  double obs[4];
  task->reset(rng, obs);
  // Keep the pole up with a simple PD push so the time limit is reached.
  StepResult r;
  std::string error;
  std::vector<double> saved;
  double obsAt500[4] = {0};
  for (int t = 0; t < 1000; ++t) {
    if (t == 500) saved = task->getState();
    double a[1] = {
        std::clamp(2.0 * obs[1] + 0.5 * obs[3] + 0.05 * obs[0] + 0.1 * obs[2], -1.0, 1.0)};
    ASSERT_TRUE(task->step(a, 1, obs, &r, &error)) << error;
    if (t == 500) std::copy(obs, obs + 4, obsAt500);
    ASSERT_FALSE(r.terminated) << "step " << t;
    EXPECT_EQ(r.truncated, t == 999);
  }
  ASSERT_TRUE(task->setState(saved, &error)) << error;
  EXPECT_EQ(task->episodeStep(), 500);
  double a[1] = {0};
  task->observe(obs);
  a[0] = std::clamp(2.0 * obs[1] + 0.5 * obs[3] + 0.05 * obs[0] + 0.1 * obs[2], -1.0, 1.0);
  ASSERT_TRUE(task->step(a, 1, obs, &r, &error));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(obs[i], obsAt500[i]);
  EXPECT_FALSE(task->setState(std::vector<double>(3, 0.0), &error));
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
