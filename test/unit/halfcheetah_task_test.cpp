#include "e2dc/sim/halfcheetah_task.h"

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

TEST(HalfCheetahTask, ObservationIsQposFromOneThenQvel) {
  auto task = makeAs<HalfCheetahTask>("halfcheetah");
  ASSERT_TRUE(task);
  std::vector<double> qpos(9), qvel(9);
  for (int i = 0; i < 9; ++i) {
    qpos[i] = 0.01 * (i + 1);
    qvel[i] = -0.5 * (i + 1);  // up to -4.5: no clipping in this task
  }
  qvel[8] = 25.0;
  setJointState(task.get(), qpos, qvel);
  std::vector<double> obs(17);
  task->observe(obs.data());
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], qpos[i + 1]) << i;
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[8 + i], qvel[i]) << i;
}

TEST(HalfCheetahTask, RewardIsForwardVelocityMinusControlCost) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HalfCheetahTask>("halfcheetah");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(17);
  task->reset(rng, obs.data());
  setJointState(task.get(), {0.3}, {2.0});
  const double xBefore = task->data()->qpos[0];
  const std::vector<double> a = {0.5, -1.0, 0.25, 0.0, 1.0, -0.5};
  StepResult r;
  std::string error;
  ASSERT_TRUE(task->step(a.data(), 6, obs.data(), &r, &error)) << error;
  const double xAfter = task->data()->qpos[0];
  EXPECT_GT(xAfter - xBefore, 0.05);  // it did move forward
  EXPECT_DOUBLE_EQ(term(*task, r, "forward"), (xAfter - xBefore) / 0.05);
  EXPECT_DOUBLE_EQ(term(*task, r, "control"), -0.1 * (0.25 + 1.0 + 0.0625 + 0.0 + 1.0 + 0.25));
  EXPECT_FALSE(hasTerm(*task, "healthy"));
  EXPECT_FALSE(hasTerm(*task, "contact"));
  EXPECT_DOUBLE_EQ(r.reward, term(*task, r, "forward") + term(*task, r, "control"));
  EXPECT_FALSE(r.terminated);
  // Actions outside [-1, 1] are clipped before they become ctrl and enter the cost.
  const std::vector<double> big = {3, 3, 3, 3, 3, 3};
  ASSERT_TRUE(task->step(big.data(), 6, obs.data(), &r, &error)) << error;
  EXPECT_DOUBLE_EQ(term(*task, r, "control"), -0.1 * 6);
}

TEST(HalfCheetahTask, NeverTerminatesEvenUpsideDown) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HalfCheetahTask>("halfcheetah");
  ASSERT_TRUE(task);
  Rng rng(2);
  std::vector<double> obs(17), a(6, 0.0);
  task->reset(rng, obs.data());
  setJointState(task.get(), {0.0, 0.0, 3.14159}, {});
  StepResult r;
  std::string error;
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(task->step(a.data(), 6, obs.data(), &r, &error)) << error;
    EXPECT_FALSE(r.terminated);
  }
}

TEST(HalfCheetahTask, ResetNoiseIsUniformOnQposAndNormalOnQvel) {
  auto task = makeAs<HalfCheetahTask>("halfcheetah");
  ASSERT_TRUE(task);
  EXPECT_EQ(task->config().qposUniform, 0.1);
  EXPECT_EQ(task->config().qvelUniform, 0.0);
  EXPECT_EQ(task->config().qvelNormal, 0.1);
  // Normal draws exceed the uniform bound now and then; uniform ones never do.
  Rng rng(4);
  std::vector<double> obs(17);
  bool beyond = false;
  for (int ep = 0; ep < 200; ++ep) {
    task->reset(rng, obs.data());
    for (int i = 0; i < 9; ++i) beyond = beyond || std::fabs(task->data()->qvel[i]) > 0.1;
    for (int i = 0; i < 9; ++i) ASSERT_LE(std::fabs(task->data()->qpos[i]), 0.1);
  }
  EXPECT_TRUE(beyond);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
