#include "e2dc/sim/swimmer_task.h"

#include <gtest/gtest.h>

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

TEST(SwimmerTask, ObservationIsQposFromTwoThenQvel) {
  auto task = makeAs<SwimmerTask>("swimmer");
  ASSERT_TRUE(task);
  const std::vector<double> qpos = {1.5, -2.0, 0.3, -0.4, 0.5};
  const std::vector<double> qvel = {11.0, -12.0, 0.1, -0.2, 30.0};  // not clipped
  setJointState(task.get(), qpos, qvel);
  std::vector<double> obs(8);
  task->observe(obs.data());
  for (int i = 0; i < 3; ++i) EXPECT_EQ(obs[i], qpos[i + 2]) << i;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(obs[3 + i], qvel[i]) << i;
}

TEST(SwimmerTask, RewardIsVelocityOfSlider1MinusTinyControlCost) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<SwimmerTask>("swimmer");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(8);
  task->reset(rng, obs.data());
  setJointState(task.get(), {0.0, 0.0, 0.0, 0.0, 0.0}, {1.0, 0.5, 0.0, 0.0, 0.0});
  const double xBefore = task->data()->qpos[0];
  const std::vector<double> a = {1.0, -0.5};
  StepResult r;
  std::string error;
  ASSERT_TRUE(task->step(a.data(), 2, obs.data(), &r, &error)) << error;
  const double xAfter = task->data()->qpos[0];
  EXPECT_GT(xAfter, xBefore);
  EXPECT_DOUBLE_EQ(term(*task, r, "forward"), (xAfter - xBefore) / 0.04);
  EXPECT_DOUBLE_EQ(term(*task, r, "control"), -1e-4 * 1.25);
  EXPECT_FALSE(hasTerm(*task, "healthy"));
  EXPECT_FALSE(r.terminated);
}

TEST(SwimmerTask, NothingCollidesAndTheFluidSlowsAGlide) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<SwimmerTask>("swimmer");
  ASSERT_TRUE(task);
  EXPECT_EQ(task->model()->opt.collision, mjCOL_PAIR);
  Rng rng(1);
  std::vector<double> obs(8), a(2, 0.0);
  task->reset(rng, obs.data());
  setJointState(task.get(), {}, {1.0});
  StepResult r;
  std::string error;
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(task->step(a.data(), 2, obs.data(), &r, &error)) << error;
    EXPECT_EQ(task->data()->ncon, 0);
  }
  EXPECT_LT(task->data()->qvel[0], 0.5);  // viscosity 0.1 and density 4000 drag it down
  EXPECT_GT(task->data()->qvel[0], 0.0);
  EXPECT_EQ(task->config().qposUniform, 0.1);
  EXPECT_EQ(task->config().qvelUniform, 0.1);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
