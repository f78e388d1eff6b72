#include "e2dc/sim/humanoid_standup_task.h"

#include <gtest/gtest.h>

#include <algorithm>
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

using L = HumanoidObsLayout;

TEST(HumanoidStandupTask, StartsLyingWithTheHumanoidObservation) {
  auto task = makeAs<HumanoidStandupTask>("humanoidstandup");
  ASSERT_TRUE(task);
  EXPECT_DOUBLE_EQ(task->model()->qpos0[2], 0.105);
  EXPECT_EQ(task->model()->nbody, 14);
  Rng rng(1);
  std::vector<double> obs(L::kSize);
  task->reset(rng, obs.data());
  const mjData* d = task->data();
  for (int i = 0; i < 22; ++i) EXPECT_EQ(obs[L::kQpos + i], d->qpos[2 + i]) << i;
  for (int i = 0; i < 23; ++i) EXPECT_EQ(obs[L::kQvel + i], d->qvel[i]) << i;
  for (int i = 0; i < 140; ++i) EXPECT_EQ(obs[L::kCinert + i], d->cinert[i]) << i;
  for (int i = 0; i < 84; ++i) EXPECT_EQ(obs[L::kCvel + i], d->cvel[i]) << i;
  for (int i = 0; i < 23; ++i) EXPECT_EQ(obs[L::kActuator + i], d->qfrc_actuator[i]) << i;
  for (int i = 0; i < 84; ++i) EXPECT_EQ(obs[L::kCfrcExt + i], d->cfrc_ext[i]) << i;
}

TEST(HumanoidStandupTask, RewardIsHeightOverTimestepMinusCostsPlusOne) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HumanoidStandupTask>("humanoidstandup");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(L::kSize), a(17, -1.0);
  task->reset(rng, obs.data());
  StepResult r;
  std::string error;
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(task->step(a.data(), 17, obs.data(), &r, &error)) << error;
    const mjData* d = task->data();
    double impact = 0.0;
    for (int i = 0; i < 84; ++i) impact += d->cfrc_ext[i] * d->cfrc_ext[i];
    EXPECT_DOUBLE_EQ(term(*task, r, "standup"), d->qpos[2] / 0.003);
    EXPECT_NEAR(term(*task, r, "control"), -0.1 * 17 * 0.16, 1e-12);
    EXPECT_DOUBLE_EQ(term(*task, r, "contact"), -std::min(5e-7 * impact, 10.0));
    EXPECT_EQ(term(*task, r, "healthy"), 1.0);
    EXPECT_FALSE(r.terminated);
  }
}

TEST(HumanoidStandupTask, ContactCostIsCappedAtTen) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HumanoidStandupTask>("humanoidstandup");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(L::kSize), a(17, 0.0);
  task->reset(rng, obs.data());
  // Slammed into the floor at 10 m/s: the impact forces are far beyond the cap.
  setJointState(task.get(), {0.0, 0.0, 0.3}, {0.0, 0.0, -10.0});
  StepResult r;
  std::string error;
  double worst = 0.0;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(task->step(a.data(), 17, obs.data(), &r, &error)) << error;
    ASSERT_FALSE(r.diverged) << r.warning;
    const mjData* d = task->data();
    double impact = 0.0;
    for (int i = 0; i < 84; ++i) impact += d->cfrc_ext[i] * d->cfrc_ext[i];
    worst = std::max(worst, 5e-7 * impact);
    EXPECT_GE(term(*task, r, "contact"), -10.0);
    EXPECT_DOUBLE_EQ(term(*task, r, "contact"), -std::min(5e-7 * impact, 10.0));
  }
  EXPECT_GT(worst, 10.0) << "the scripted impact did not reach the cap";
}

TEST(HumanoidStandupTask, NeverTerminatesAndNoiseIsUniform) {
  FailOnMujocoWarning noWarnings;
  auto task = makeAs<HumanoidStandupTask>("humanoidstandup");
  ASSERT_TRUE(task);
  const mjModel* m = task->model();
  Rng rng(6);
  std::vector<double> obs(L::kSize), a(17, 0.0);
  double sumSq = 0.0;
  int n = 0;
  for (int ep = 0; ep < 500; ++ep) {
    task->reset(rng, obs.data());
    for (int i = 0; i < m->nq; ++i) {
      if (i >= 3 && i < 7) continue;  // the root quaternion: mj_forward normalizes it
      const double e = task->data()->qpos[i] - m->qpos0[i];
      ASSERT_LE(std::fabs(e), 0.01);
      sumSq += e * e;
      ++n;
    }
    for (int i = 0; i < m->nv; ++i) ASSERT_LE(std::fabs(task->data()->qvel[i]), 0.01);
  }
  EXPECT_NEAR(std::sqrt(sumSq / n), 0.01 / std::sqrt(3.0), 0.0003);
  // Lying still (height far below any healthy range) never ends the episode.
  StepResult r;
  std::string error;
  for (int k = 0; k < 100; ++k) {
    ASSERT_TRUE(task->step(a.data(), 17, obs.data(), &r, &error)) << error;
    EXPECT_FALSE(r.terminated);
  }
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
