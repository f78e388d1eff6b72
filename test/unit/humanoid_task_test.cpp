#include "e2dc/sim/humanoid_task.h"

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

using L = HumanoidObsLayout;

// Standing at qpos0 with every hinge bent a little and a distinct velocity on every dof.
void setDistinctState(MujocoTask* task) {
  const mjModel* m = task->model();
  std::vector<double> qpos(m->qpos0, m->qpos0 + m->nq), qvel(m->nv);
  for (int i = 7; i < m->nq; ++i) qpos[i] = 0.01 * (i - 6) * ((i % 2) ? 1 : -1);
  for (int i = 0; i < m->nv; ++i) qvel[i] = 0.1 * i - 1.0;
  setJointState(task, qpos, qvel);
}

TEST(HumanoidTask, LayoutAddsUpTo376) {
  EXPECT_EQ(L::kQvel, 22);
  EXPECT_EQ(L::kCinert, 45);
  EXPECT_EQ(L::kCvel, 185);
  EXPECT_EQ(L::kActuator, 269);
  EXPECT_EQ(L::kCfrcExt, 292);
  EXPECT_EQ(L::kSize, 376);
  auto task = makeAs<HumanoidTask>("humanoid");
  ASSERT_TRUE(task);
  EXPECT_EQ(task->model()->nbody, 14);  // world + 13 bodies: all enter the observation
  EXPECT_DOUBLE_EQ(task->model()->qpos0[2], 1.4);
}

TEST(HumanoidTask, ObservationBlocksElementByElement) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HumanoidTask>("humanoid");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(L::kSize), a(17, 0.0);
  task->reset(rng, obs.data());
  // Step once with a non-zero action so qfrc_actuator is non-zero, and a few more so the feet
  // touch the floor and cfrc_ext has contact forces.
  for (auto& v : a) v = 0.5;
  StepResult r;
  std::string error;
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(task->step(a.data(), 17, obs.data(), &r, &error));
  const mjModel* m = task->model();
  const mjData* d = task->data();
  for (int i = 0; i < 22; ++i) EXPECT_EQ(obs[L::kQpos + i], d->qpos[2 + i]) << i;
  for (int i = 0; i < 23; ++i) EXPECT_EQ(obs[L::kQvel + i], d->qvel[i]) << i;
  for (int i = 0; i < 140; ++i) EXPECT_EQ(obs[L::kCinert + i], d->cinert[i]) << i;
  for (int i = 0; i < 84; ++i) EXPECT_EQ(obs[L::kCvel + i], d->cvel[i]) << i;
  for (int i = 0; i < 23; ++i) EXPECT_EQ(obs[L::kActuator + i], d->qfrc_actuator[i]) << i;
  for (int i = 0; i < 84; ++i) EXPECT_EQ(obs[L::kCfrcExt + i], d->cfrc_ext[i]) << i;
  // The blocks are really filled: the world's row of cinert is zero, the torso's is not; the
  // actuators push; something touches the floor.
  for (int i = 0; i < 10; ++i) EXPECT_EQ(obs[L::kCinert + i], 0.0);
  EXPECT_NEAR(obs[L::kCinert + 10 + 9], m->body_mass[1], 1e-9);  // cinert's last value: mass
  double actuation = 0.0, contact = 0.0;
  for (int i = 0; i < 23; ++i) actuation += std::fabs(obs[L::kActuator + i]);
  for (int i = 0; i < 84; ++i) contact += std::fabs(obs[L::kCfrcExt + i]);
  EXPECT_GT(actuation, 1.0);
  EXPECT_GT(contact, 1.0);
}

TEST(HumanoidTask, ObservationOfAHandSetState) {
  auto task = makeAs<HumanoidTask>("humanoid");
  ASSERT_TRUE(task);
  setDistinctState(task.get());
  const mjData* d = task->data();
  std::vector<double> obs(L::kSize);
  task->observe(obs.data());
  for (int i = 0; i < 22; ++i) EXPECT_EQ(obs[L::kQpos + i], d->qpos[2 + i]) << i;
  for (int i = 0; i < 23; ++i) EXPECT_EQ(obs[L::kQvel + i], 0.1 * i - 1.0) << i;
  for (int i = 0; i < 140; ++i) EXPECT_EQ(obs[L::kCinert + i], d->cinert[i]) << i;
  for (int i = 0; i < 84; ++i) EXPECT_EQ(obs[L::kCvel + i], d->cvel[i]) << i;
  // The root's cvel is its spatial velocity: angular part equals qvel[3:6] in the world frame.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(obs[L::kCvel + 6 + i], 0.1 * (3 + i) - 1.0, 1e-9);
}

TEST(HumanoidTask, ForwardRewardUsesTheCentreOfMassAndControlTheScaledCtrl) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HumanoidTask>("humanoid");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(L::kSize);
  task->reset(rng, obs.data());
  const mjModel* m = task->model();
  auto com = [&]() {
    double mx = 0.0, mass = 0.0;
    for (int b = 0; b < m->nbody; ++b) {
      mx += m->body_mass[b] * task->data()->xipos[3 * b];
      mass += m->body_mass[b];
    }
    return mx / mass;
  };
  setJointState(task.get(), {}, {1.0});
  const double before = com();
  EXPECT_DOUBLE_EQ(task->forwardPosition(), before);
  std::vector<double> a(17, 1.0);
  a[0] = -0.5;
  StepResult r;
  std::string error;
  ASSERT_TRUE(task->step(a.data(), 17, obs.data(), &r, &error)) << error;
  const double after = com();
  EXPECT_GT(after - before, 0.005);
  EXPECT_NEAR(term(*task, r, "forward"), 1.25 * (after - before) / 0.015, 1e-12);
  // ctrl = 0.4 * action: 16 at 0.4 and one at -0.2.
  EXPECT_NEAR(term(*task, r, "control"), -0.1 * (16 * 0.16 + 0.04), 1e-15);
  EXPECT_EQ(term(*task, r, "healthy"), 5.0);
  EXPECT_FALSE(hasTerm(*task, "contact"));
  EXPECT_FALSE(r.terminated);
  for (int i = 0; i < 17; ++i) EXPECT_DOUBLE_EQ(task->data()->ctrl[i], 0.4 * a[i]);
}

TEST(HumanoidTask, HealthyStrictlyBetweenOneAndTwoMetres) {
  auto task = makeAs<HumanoidTask>("humanoid");
  ASSERT_TRUE(task);
  auto healthyAt = [&](double z) {
    setJointState(task.get(), {0.0, 0.0, z}, {});
    return task->isHealthy();
  };
  EXPECT_TRUE(healthyAt(1.4));
  EXPECT_FALSE(healthyAt(1.0));
  EXPECT_TRUE(healthyAt(1.0 + 1e-9));
  EXPECT_FALSE(healthyAt(2.0));
  EXPECT_TRUE(healthyAt(2.0 - 1e-9));
}

// Gymnasium v4's humanoid.xml: both hip_y joints -110..20 degrees (only the standup model has
// -120 on the left). MuJoCo stores the range in radians.
TEST(HumanoidTask, HipYJointRangesAreGymnasiums) {
  auto expectRange = [](const std::string& task, const char* joint, double lo, double hi) {
    auto t = makeAs<MujocoTask>(task);
    ASSERT_TRUE(t);
    const mjModel* m = t->model();
    const int j = mj_name2id(m, mjOBJ_JOINT, joint);
    ASSERT_GE(j, 0) << joint;
    EXPECT_NEAR(m->jnt_range[2 * j] * 180 / M_PI, lo, 1e-9) << task << " " << joint;
    EXPECT_NEAR(m->jnt_range[2 * j + 1] * 180 / M_PI, hi, 1e-9) << task << " " << joint;
  };
  expectRange("humanoid", "left_hip_y", -110, 20);
  expectRange("humanoid", "right_hip_y", -110, 20);
  expectRange("humanoidstandup", "left_hip_y", -120, 20);
  expectRange("humanoidstandup", "right_hip_y", -110, 20);
}

TEST(HumanoidTask, ZeroActionFallsTerminatesAndPaysTheBonus) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HumanoidTask>("humanoid");
  ASSERT_TRUE(task);
  Rng rng(2);
  std::vector<double> obs(L::kSize), a(17, 0.0);
  task->reset(rng, obs.data());
  StepResult r;
  std::string error;
  int steps = 0;
  while (!r.terminated && steps < 1000) {
    ASSERT_TRUE(task->step(a.data(), 17, obs.data(), &r, &error)) << error;
    ++steps;
    EXPECT_EQ(term(*task, r, "healthy"), 5.0);
    EXPECT_EQ(r.terminated, !task->isHealthy());
  }
  EXPECT_TRUE(r.terminated) << "an unactuated humanoid must fall";
  EXPECT_FALSE(r.diverged);
  EXPECT_LE(task->data()->qpos[2], 1.0);
  EXPECT_EQ(task->config().qposUniform, 0.01);
  EXPECT_EQ(task->config().qvelUniform, 0.01);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
