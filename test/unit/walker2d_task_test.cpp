#include "e2dc/sim/walker2d_task.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "task_test_helpers.h"

namespace e2dc {
namespace sim {
namespace {

using testing::FailOnMujocoWarning;
using testing::makeAs;
using testing::setJointState;
using testing::term;

constexpr double kEps = 1e-9;

std::vector<double> standing() {
  return {0.0, 1.25, 0.0, 0, 0, 0, 0, 0, 0};
}

TEST(Walker2dTask, ObservationIsQposFromOneThenClippedQvel) {
  auto task = makeAs<Walker2dTask>("walker2d");
  ASSERT_TRUE(task);
  std::vector<double> qpos(9), qvel(9);
  for (int i = 0; i < 9; ++i) {
    qpos[i] = 0.1 * i - 0.4;
    qvel[i] = 3.0 * i - 12.0;  // -12 .. 12: the ends are clipped
  }
  setJointState(task.get(), qpos, qvel);
  std::vector<double> obs(17);
  task->observe(obs.data());
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], qpos[i + 1]) << i;
  for (int i = 0; i < 9; ++i)
    EXPECT_EQ(obs[8 + i], std::fmax(-10.0, std::fmin(10.0, qvel[i]))) << i;
  EXPECT_EQ(obs[8], -10.0);
  EXPECT_EQ(obs[16], 10.0);
}

TEST(Walker2dTask, HealthyOnlyStrictlyInsideHeightAndAngle) {
  auto task = makeAs<Walker2dTask>("walker2d");
  ASSERT_TRUE(task);
  auto healthyWith = [&](int i, double v) {
    std::vector<double> qpos = standing();
    qpos[i] = v;
    setJointState(task.get(), qpos, {});
    return task->isHealthy();
  };
  EXPECT_TRUE(healthyWith(1, 1.25));
  EXPECT_FALSE(healthyWith(1, 0.8));
  EXPECT_TRUE(healthyWith(1, 0.8 + kEps));
  EXPECT_FALSE(healthyWith(1, 2.0));
  EXPECT_TRUE(healthyWith(1, 2.0 - kEps));
  EXPECT_FALSE(healthyWith(2, 1.0));
  EXPECT_TRUE(healthyWith(2, 1.0 - kEps));
  EXPECT_FALSE(healthyWith(2, -1.0));
  EXPECT_TRUE(healthyWith(2, -1.0 + kEps));
  // Joint angles and velocities do not matter.
  EXPECT_TRUE(healthyWith(5, 500.0));
}

TEST(Walker2dTask, RewardTermsAndTerminationOnAStep) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<Walker2dTask>("walker2d");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(17);
  task->reset(rng, obs.data());
  setJointState(task.get(), standing(), {-0.5});
  const double xBefore = task->data()->qpos[0];
  const std::vector<double> a = {1, 1, 1, -1, -1, 0};
  StepResult r;
  std::string error;
  ASSERT_TRUE(task->step(a.data(), 6, obs.data(), &r, &error)) << error;
  const double xAfter = task->data()->qpos[0];
  EXPECT_LT(xAfter, xBefore);  // moving backwards gives a negative forward term
  EXPECT_DOUBLE_EQ(term(*task, r, "forward"), (xAfter - xBefore) / 0.008);
  EXPECT_DOUBLE_EQ(term(*task, r, "control"), -1e-3 * 5);
  EXPECT_EQ(term(*task, r, "healthy"), 1.0);
  EXPECT_FALSE(r.terminated);
  setJointState(task.get(), {0.0, 1.25, 1.2}, {});
  ASSERT_TRUE(task->step(a.data(), 6, obs.data(), &r, &error)) << error;
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(term(*task, r, "healthy"), 1.0);
}

TEST(Walker2dTask, FeetHaveTheirOwnFriction) {
  auto task = makeAs<Walker2dTask>("walker2d");
  ASSERT_TRUE(task);
  const mjModel* m = task->model();
  const int right = mj_name2id(m, mjOBJ_GEOM, "foot_geom");
  const int left = mj_name2id(m, mjOBJ_GEOM, "foot_left_geom");
  ASSERT_GE(right, 0);
  ASSERT_GE(left, 0);
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * right], 0.9);
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * left], 1.9);
  EXPECT_EQ(task->config().qposUniform, 0.005);
  EXPECT_EQ(task->config().qvelUniform, 0.005);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
