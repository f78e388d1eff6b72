#include "e2dc/sim/ant_task.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// A pose with distinct values everywhere (unit quaternion tilted a little about x).
std::vector<double> distinctQpos() {
  std::vector<double> q = {0.1, -0.2, 0.6, std::cos(0.05), std::sin(0.05), 0.0, 0.0};
  for (int i = 0; i < 8; ++i) q.push_back(0.05 * (i + 1) * (i % 2 ? 1 : -1));
  return q;
}

std::vector<double> distinctQvel() {
  std::vector<double> v;
  for (int i = 0; i < 14; ++i) v.push_back(0.3 * i - 2.0);
  return v;
}

TEST(AntTask, ObservationIsQposFromTwoThenQvel) {
  auto task = makeAs<AntTask>("ant");
  ASSERT_TRUE(task);
  EXPECT_FALSE(task->usesContactForces());
  const std::vector<double> qpos = distinctQpos(), qvel = distinctQvel();
  setJointState(task.get(), qpos, qvel);
  std::vector<double> obs(27);
  task->observe(obs.data());
  for (int i = 0; i < 13; ++i) EXPECT_EQ(obs[i], qpos[i + 2]) << i;
  for (int i = 0; i < 14; ++i) EXPECT_EQ(obs[13 + i], qvel[i]) << i;
}

TEST(AntTask, ContactVariantAppendsClippedContactForcesAndCostsThem) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<AntTask>("ant_contact");
  ASSERT_TRUE(task);
  EXPECT_TRUE(task->usesContactForces());
  EXPECT_EQ(task->spec().obsDim, 111);
  EXPECT_EQ(task->model()->nbody, 14);
  Rng rng(1);
  std::vector<double> obs(111), a(8, 0.0);
  task->reset(rng, obs.data());
  StepResult r;
  std::string error;
  // Let it land: the legs then press on the floor and cfrc_ext has entries beyond +-1.
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(task->step(a.data(), 8, obs.data(), &r, &error));
  const mjData* d = task->data();
  double sum = 0.0;
  bool clipped = false;
  for (int i = 0; i < 84; ++i) {
    const double c = std::clamp(d->cfrc_ext[i], -1.0, 1.0);
    clipped = clipped || std::fabs(d->cfrc_ext[i]) > 1.0;
    EXPECT_EQ(obs[27 + i], c) << i;
    sum += c * c;
  }
  EXPECT_TRUE(clipped) << "expected contact forces beyond the clip range";
  EXPECT_GT(sum, 0.0);
  EXPECT_DOUBLE_EQ(term(*task, r, "contact"), -5e-4 * sum);
  for (int i = 0; i < 13; ++i) EXPECT_EQ(obs[i], d->qpos[i + 2]) << i;
  for (int i = 0; i < 14; ++i) EXPECT_EQ(obs[13 + i], d->qvel[i]) << i;
}

TEST(AntTask, NoContactCostWithoutContactForces) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<AntTask>("ant");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(27), a(8, 0.0);
  task->reset(rng, obs.data());
  StepResult r;
  std::string error;
  EXPECT_FALSE(hasTerm(*task, "contact"));
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(task->step(a.data(), 8, obs.data(), &r, &error));
    // Nothing besides the three named terms (the feet touch the floor from the first steps).
    EXPECT_EQ(r.reward,
              term(*task, r, "forward") + term(*task, r, "control") + term(*task, r, "healthy"));
  }
}

TEST(AntTask, ForwardVelocityIsTheTorsosAndControlCostIsHalfTheSquares) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<AntTask>("ant");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(27);
  task->reset(rng, obs.data());
  setJointState(task.get(), distinctQpos(), {1.5, 0, 0, 0, 0, 0});
  const int torso = mj_name2id(task->model(), mjOBJ_BODY, "torso");
  ASSERT_EQ(torso, 1);
  const double xBefore = task->data()->xpos[3 * torso];
  const std::vector<double> a = {1, -1, 0.5, -0.5, 0, 0, 0.1, 0.2};
  StepResult r;
  std::string error;
  ASSERT_TRUE(task->step(a.data(), 8, obs.data(), &r, &error)) << error;
  const double xAfter = task->data()->xpos[3 * torso];
  EXPECT_GT(xAfter - xBefore, 0.03);
  EXPECT_DOUBLE_EQ(term(*task, r, "forward"), (xAfter - xBefore) / 0.05);
  EXPECT_DOUBLE_EQ(term(*task, r, "control"), -0.5 * (1 + 1 + 0.25 + 0.25 + 0.01 + 0.04));
  EXPECT_EQ(term(*task, r, "healthy"), 1.0);
  EXPECT_FALSE(r.terminated);
}

TEST(AntTask, HealthyInTheClosedHeightRangeAndFinite) {
  auto task = makeAs<AntTask>("ant");
  ASSERT_TRUE(task);
  auto healthyAt = [&](double z) {
    std::vector<double> qpos = distinctQpos();
    qpos[2] = z;
    setJointState(task.get(), qpos, {});
    return task->isHealthy();
  };
  EXPECT_TRUE(healthyAt(0.5));
  EXPECT_TRUE(healthyAt(0.2));
  EXPECT_FALSE(healthyAt(0.2 - kEps));
  EXPECT_TRUE(healthyAt(1.0));
  EXPECT_FALSE(healthyAt(1.0 + kEps));
  healthyAt(0.5);
  task->data()->qvel[7] = INFINITY;
  EXPECT_FALSE(task->isHealthy());
  task->data()->qvel[7] = 0.0;
  task->data()->qpos[9] = std::nan("");
  EXPECT_FALSE(task->isHealthy());
}

TEST(AntTask, TerminatesWhenTooHighAndPaysTheBonus) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<AntTask>("ant");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(27), a(8, 0.0);
  task->reset(rng, obs.data());
  std::vector<double> qpos = distinctQpos();
  qpos[2] = 1.5;
  setJointState(task.get(), qpos, {});
  StepResult r;
  std::string error;
  ASSERT_TRUE(task->step(a.data(), 8, obs.data(), &r, &error)) << error;
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(term(*task, r, "healthy"), 1.0);
  EXPECT_EQ(task->config().qposUniform, 0.1);
  EXPECT_EQ(task->config().qvelNormal, 0.1);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
