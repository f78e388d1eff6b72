#include "e2dc/sim/hopper_task.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "task_test_helpers.h"

namespace e2dc {
namespace sim {
namespace {

using testing::FailOnMujocoWarning;
using testing::hasTerm;
using testing::makeAs;
using testing::setJointState;
using testing::term;

constexpr double kEps = 1e-9;

// A standing pose: height 1.25 (qpos0, rootz has ref 1.25), upright, joints straight.
std::vector<double> standing() {
  return {0.0, 1.25, 0.0, 0.0, 0.0, 0.0};
}

TEST(HopperTask, ObservationIsQposFromOneThenClippedQvel) {
  auto task = makeAs<HopperTask>("hopper");
  ASSERT_TRUE(task);
  EXPECT_DOUBLE_EQ(task->model()->qpos0[1], 1.25);
  const std::vector<double> qpos = {0.7, 1.2, 0.05, -0.3, -0.2, 0.1};
  const std::vector<double> qvel = {15.0, -12.0, 9.5, -10.0, 10.0, -3.0};
  setJointState(task.get(), qpos, qvel);
  std::vector<double> obs(11);
  task->observe(obs.data());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(obs[i], qpos[i + 1]) << i;
  const std::vector<double> clipped = {10.0, -10.0, 9.5, -10.0, 10.0, -3.0};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(obs[5 + i], clipped[i]) << i;
}

TEST(HopperTask, HealthyOnlyStrictlyInsideEveryBound) {
  auto task = makeAs<HopperTask>("hopper");
  ASSERT_TRUE(task);
  auto healthyWith = [&](int qposIndex, double qposValue, int qvelIndex, double qvelValue) {
    std::vector<double> qpos = standing(), qvel(6, 0.0);
    if (qposIndex >= 0) qpos[qposIndex] = qposValue;
    if (qvelIndex >= 0) qvel[qvelIndex] = qvelValue;
    setJointState(task.get(), qpos, qvel);
    return task->isHealthy();
  };
  EXPECT_TRUE(healthyWith(-1, 0, -1, 0));
  // Height qpos[1] > 0.7, no upper bound (qpos[1] is not in the state range check).
  EXPECT_FALSE(healthyWith(1, 0.7, -1, 0));
  EXPECT_TRUE(healthyWith(1, 0.7 + kEps, -1, 0));
  EXPECT_TRUE(healthyWith(1, 500.0, -1, 0));
  // Angle qpos[2] in (-0.2, 0.2).
  EXPECT_FALSE(healthyWith(2, 0.2, -1, 0));
  EXPECT_TRUE(healthyWith(2, 0.2 - kEps, -1, 0));
  EXPECT_FALSE(healthyWith(2, -0.2, -1, 0));
  EXPECT_TRUE(healthyWith(2, -0.2 + kEps, -1, 0));
  // Joint angles qpos[3:] in (-100, 100).
  EXPECT_FALSE(healthyWith(4, 100.0, -1, 0));
  EXPECT_TRUE(healthyWith(4, 100.0 - 1e-6, -1, 0));
  EXPECT_FALSE(healthyWith(5, -100.0, -1, 0));
  // Every velocity, the root's x and z included, in (-100, 100): the raw qvel, not the clipped.
  EXPECT_FALSE(healthyWith(-1, 0, 0, 100.0));
  EXPECT_TRUE(healthyWith(-1, 0, 0, 100.0 - 1e-6));
  EXPECT_FALSE(healthyWith(-1, 0, 1, -100.0));
  EXPECT_TRUE(healthyWith(-1, 0, 1, -100.0 + 1e-6));
  EXPECT_FALSE(healthyWith(-1, 0, 5, 100.0));
  EXPECT_FALSE(healthyWith(-1, 0, 3, std::nan("")));
}

TEST(HopperTask, RewardTermsAndTerminationOnAStep) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HopperTask>("hopper");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(11);
  task->reset(rng, obs.data());
  // Healthy, sliding forward at 1 m/s.
  setJointState(task.get(), standing(), {1.0, 0, 0, 0, 0, 0});
  double xBefore = task->data()->qpos[0];
  const std::vector<double> a = {0.5, -0.5, 1.0};
  StepResult r;
  std::string error;
  ASSERT_TRUE(task->step(a.data(), 3, obs.data(), &r, &error)) << error;
  double xAfter = task->data()->qpos[0];
  EXPECT_NEAR((xAfter - xBefore) / 0.008, 1.0, 0.05);
  EXPECT_DOUBLE_EQ(term(*task, r, "forward"), (xAfter - xBefore) / 0.008);
  EXPECT_DOUBLE_EQ(term(*task, r, "control"), -1e-3 * 1.5);
  EXPECT_EQ(term(*task, r, "healthy"), 1.0);
  EXPECT_FALSE(hasTerm(*task, "contact"));
  EXPECT_DOUBLE_EQ(r.reward, term(*task, r, "forward") + 1.0 + term(*task, r, "control"));
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.terminated, !task->isHealthy());
  // Tilted past 0.2 rad: the step terminates, and its healthy bonus is still paid.
  setJointState(task.get(), {0.0, 1.25, 0.3, 0, 0, 0}, {});
  xBefore = task->data()->qpos[0];
  ASSERT_TRUE(task->step(a.data(), 3, obs.data(), &r, &error)) << error;
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_FALSE(r.diverged);
  EXPECT_EQ(term(*task, r, "healthy"), 1.0);
  EXPECT_DOUBLE_EQ(r.reward, term(*task, r, "forward") + 1.0 + term(*task, r, "control"));
  // Too low: terminates as well.
  setJointState(task.get(), {0.0, 0.6, 0.0, 0, 0, 0}, {});
  ASSERT_TRUE(task->step(a.data(), 3, obs.data(), &r, &error)) << error;
  EXPECT_TRUE(r.terminated);
}

TEST(HopperTask, ZeroActionFallsAndTerminates) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HopperTask>("hopper");
  ASSERT_TRUE(task);
  Rng rng(3);
  std::vector<double> obs(11), a(3, 0.0);
  task->reset(rng, obs.data());
  StepResult r;
  std::string error;
  int steps = 0;
  while (!r.terminated && steps < 1000) {
    ASSERT_TRUE(task->step(a.data(), 3, obs.data(), &r, &error)) << error;
    ++steps;
  }
  EXPECT_TRUE(r.terminated) << "an unactuated hopper must fall";
  EXPECT_FALSE(r.diverged);
  EXPECT_FALSE(task->isHealthy());
  EXPECT_GT(steps, 5);
}

TEST(HopperTask, ResetNoiseConfig) {
  auto task = makeAs<HopperTask>("hopper");
  ASSERT_TRUE(task);
  EXPECT_EQ(task->config().qposUniform, 0.005);
  EXPECT_EQ(task->config().qvelUniform, 0.005);
  EXPECT_EQ(task->config().qvelNormal, 0.0);
  Rng rng(2);
  std::vector<double> obs(11);
  for (int ep = 0; ep < 100; ++ep) {
    task->reset(rng, obs.data());
    EXPECT_TRUE(task->isHealthy());
  }
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
