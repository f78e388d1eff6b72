// Properties every Gym-style MuJoCo task shares: the dimension table of the public benchmark,
// the model facts (integrator, solver, gears, ranges), determinism, refusal of bad actions,
// stability under zero action, reset noise statistics, the time limit and state round trips.
#include "e2dc/sim/locomotion_task.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "task_test_helpers.h"

namespace e2dc {
namespace sim {
namespace {

using testing::FailOnMujocoWarning;
using testing::makeAs;
using testing::warningTotal;

struct TaskFacts {
  const char* name;
  int nq, nv, nu, obsDim;
  double timestep;
  int frameSkip;
  double dt;
  int integrator;
  double ctrlLimit;
  std::vector<double> gears;
};

const std::vector<TaskFacts>& facts() {
  static const std::vector<TaskFacts> table = {
      {"halfcheetah", 9, 9, 6, 17, 0.01, 5, 0.05, mjINT_EULER, 1.0, {120, 90, 60, 120, 60, 30}},
      {"hopper", 6, 6, 3, 11, 0.002, 4, 0.008, mjINT_RK4, 1.0, {200, 200, 200}},
      {"walker2d", 9, 9, 6, 17, 0.002, 4, 0.008, mjINT_RK4, 1.0, std::vector<double>(6, 100)},
      {"ant", 15, 14, 8, 27, 0.01, 5, 0.05, mjINT_RK4, 1.0, std::vector<double>(8, 150)},
      {"ant_contact", 15, 14, 8, 111, 0.01, 5, 0.05, mjINT_RK4, 1.0, std::vector<double>(8, 150)},
      {"humanoid",
       24,
       23,
       17,
       376,
       0.003,
       5,
       0.015,
       mjINT_RK4,
       0.4,
       {100, 100, 100, 100, 100, 300, 200, 100, 100, 300, 200, 25, 25, 25, 25, 25, 25}},
      {"humanoidstandup",
       24,
       23,
       17,
       376,
       0.003,
       5,
       0.015,
       mjINT_RK4,
       0.4,
       {100, 100, 100, 100, 100, 300, 200, 100, 100, 300, 200, 25, 25, 25, 25, 25, 25}},
      {"swimmer", 5, 5, 2, 8, 0.01, 4, 0.04, mjINT_RK4, 1.0, {150, 150}},
  };
  return table;
}

TEST(LocomotionTasks, AllAreRegistered) {
  const std::vector<std::string> names = taskNames();
  for (const auto& f : facts()) {
    EXPECT_NE(std::find(names.begin(), names.end(), f.name), names.end()) << f.name;
  }
}

TEST(LocomotionTasks, DimensionsAndTimestepsMatchTheTable) {
  for (const auto& f : facts()) {
    SCOPED_TRACE(f.name);
    auto task = makeAs<MujocoTask>(f.name);
    ASSERT_TRUE(task);
    const MujocoSpec& s = task->mujocoSpec();
    EXPECT_EQ(&s, &task->spec());
    EXPECT_EQ(s.name, f.name);
    EXPECT_EQ(s.nq, f.nq);
    EXPECT_EQ(s.nv, f.nv);
    EXPECT_EQ(s.nu, f.nu);
    EXPECT_EQ(s.actDim, f.nu);
    EXPECT_EQ(s.obsDim, f.obsDim);
    EXPECT_DOUBLE_EQ(s.timestep, f.timestep);
    EXPECT_EQ(s.frameSkip, f.frameSkip);
    EXPECT_DOUBLE_EQ(s.dt, f.dt);
    EXPECT_EQ(s.maxSteps, 1000);
  }
}

TEST(LocomotionTasks, RewardTermsAreTheTasksOwn) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> want = {
      {"halfcheetah", {"forward", "control"}},
      {"hopper", {"forward", "control", "healthy"}},
      {"walker2d", {"forward", "control", "healthy"}},
      {"ant", {"forward", "control", "healthy"}},
      {"ant_contact", {"forward", "control", "healthy", "contact"}},
      {"humanoid", {"forward", "control", "healthy"}},
      {"humanoidstandup", {"standup", "control", "healthy", "contact"}},
      {"swimmer", {"forward", "control"}},
  };
  ASSERT_EQ(want.size(), facts().size());
  for (const auto& w : want) {
    SCOPED_TRACE(w.first);
    auto task = makeAs<MujocoTask>(w.first);
    ASSERT_TRUE(task);
    EXPECT_EQ(task->spec().rewardTerms, w.second);
  }
}

TEST(LocomotionTasks, ModelFactsMatchThePublicModels) {
  for (const auto& f : facts()) {
    SCOPED_TRACE(f.name);
    auto task = makeAs<MujocoTask>(f.name);
    ASSERT_TRUE(task);
    const mjModel* m = task->model();
    EXPECT_EQ(m->opt.integrator, f.integrator);
    ASSERT_EQ(static_cast<int>(f.gears.size()), m->nu);
    for (int i = 0; i < m->nu; ++i) {
      EXPECT_EQ(m->actuator_trntype[i], mjTRN_JOINT) << "actuator " << i;
      EXPECT_TRUE(m->actuator_ctrllimited[i]) << "actuator " << i;
      EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i], -f.ctrlLimit) << "actuator " << i;
      EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i + 1], f.ctrlLimit) << "actuator " << i;
      EXPECT_DOUBLE_EQ(m->actuator_gear[6 * i], f.gears[i]) << "actuator " << i;
    }
  }
  auto humanoid = makeAs<MujocoTask>("humanoid");
  ASSERT_TRUE(humanoid);
  EXPECT_EQ(humanoid->model()->opt.solver, mjSOL_PGS);
  EXPECT_EQ(humanoid->model()->opt.iterations, 50);
  auto swimmer = makeAs<MujocoTask>("swimmer");
  ASSERT_TRUE(swimmer);
  EXPECT_DOUBLE_EQ(swimmer->model()->opt.viscosity, 0.1);
  EXPECT_DOUBLE_EQ(swimmer->model()->opt.density, 4000);
}

// Random actions in [-1, 1], resetting when an episode ends; records everything a task emits.
struct Trace {
  std::vector<double> obs, rewards, terms;
  std::vector<int> flags;
};

Trace runRandom(Task* task, uint64_t seed, int steps) {
  Trace t;
  Rng rng(seed), actions(seed + 1);
  const TaskSpec& s = task->spec();
  std::vector<double> obs(s.obsDim), a(s.actDim);
  task->reset(rng, obs.data());
  t.obs.insert(t.obs.end(), obs.begin(), obs.end());
  std::string error;
  for (int k = 0; k < steps; ++k) {
    for (auto& v : a) v = actions.uniform(-1.0, 1.0);
    StepResult r;
    EXPECT_TRUE(task->step(a.data(), s.actDim, obs.data(), &r, &error)) << error;
    t.obs.insert(t.obs.end(), obs.begin(), obs.end());
    t.rewards.push_back(r.reward);
    t.terms.insert(t.terms.end(), r.terms.begin(), r.terms.end());
    t.flags.push_back(r.terminated + 2 * r.truncated + 4 * r.diverged);
    EXPECT_FALSE(r.diverged) << s.name << " step " << k << ": " << r.warning;
    if (r.terminated || r.truncated) task->reset(rng, obs.data());
  }
  return t;
}

TEST(LocomotionTasks, SameSeedAndActionsGiveBitIdenticalRuns) {
  FailOnMujocoWarning noWarnings;
  for (const auto& f : facts()) {
    SCOPED_TRACE(f.name);
    auto a = makeAs<MujocoTask>(f.name);
    auto b = makeAs<MujocoTask>(f.name);
    ASSERT_TRUE(a && b);
    const Trace ta = runRandom(a.get(), 7, 150);
    const Trace tb = runRandom(b.get(), 7, 150);
    // Exact comparison on purpose: determinism means the same bits.
    EXPECT_TRUE(ta.obs == tb.obs);
    EXPECT_TRUE(ta.rewards == tb.rewards);
    EXPECT_TRUE(ta.terms == tb.terms);
    EXPECT_TRUE(ta.flags == tb.flags);
    // The reward is the sum of the task's terms, each with its sign; the unnamed slots stay 0.
    const TaskSpec& spec = a->spec();
    const size_t n = spec.rewardTerms.size();
    const int control = rewardTermIndex(spec, "control"),
              contact = rewardTermIndex(spec, "contact");
    ASSERT_GE(control, 0);
    for (size_t k = 0; k < ta.rewards.size(); ++k) {
      const double* t = &ta.terms[kMaxRewardTerms * k];
      double sum = 0.0;
      for (size_t i = 0; i < n; ++i) sum += t[i];
      for (size_t i = n; i < static_cast<size_t>(kMaxRewardTerms); ++i) EXPECT_EQ(t[i], 0.0);
      EXPECT_DOUBLE_EQ(ta.rewards[k], sum);
      EXPECT_LE(t[control], 0.0);
      if (contact >= 0) {
        EXPECT_LE(t[contact], 0.0);
      }
    }
    const Trace tc = runRandom(a.get(), 8, 20);
    EXPECT_FALSE(std::equal(tc.obs.begin(), tc.obs.end(), ta.obs.begin())) << "seed is ignored";
    EXPECT_EQ(warningTotal(a->data()), 0);
  }
}

TEST(LocomotionTasks, RefuseBadActionsWithoutTouchingTheState) {
  for (const auto& f : facts()) {
    SCOPED_TRACE(f.name);
    auto task = makeAs<MujocoTask>(f.name);
    ASSERT_TRUE(task);
    Rng rng(1);
    std::vector<double> obs(f.obsDim), a(f.nu, 0.0);
    task->reset(rng, obs.data());
    const std::vector<double> before = task->getState();
    StepResult r;
    std::string error;
    std::vector<double> longer(f.nu + 1, 0.0);
    EXPECT_FALSE(task->step(longer.data(), f.nu + 1, obs.data(), &r, &error));
    EXPECT_NE(error.find(std::to_string(f.nu + 1) + " values"), std::string::npos) << error;
    EXPECT_NE(error.find(f.name), std::string::npos) << error;
    EXPECT_FALSE(task->step(a.data(), f.nu - 1, obs.data(), &r, &error));
    for (double bad : {std::nan(""), double(INFINITY), -double(INFINITY)}) {
      a.assign(f.nu, 0.0);
      a[f.nu - 1] = bad;
      error.clear();
      EXPECT_FALSE(task->step(a.data(), f.nu, obs.data(), &r, &error));
      EXPECT_NE(error.find("action[" + std::to_string(f.nu - 1) + "]"), std::string::npos) << error;
      EXPECT_NE(error.find("not finite"), std::string::npos) << error;
    }
    EXPECT_EQ(task->episodeStep(), 0);
    EXPECT_TRUE(task->getState() == before);
  }
}

TEST(LocomotionTasks, ZeroActionFor200StepsStaysSane) {
  FailOnMujocoWarning noWarnings;
  for (const auto& f : facts()) {
    SCOPED_TRACE(f.name);
    auto task = makeAs<MujocoTask>(f.name);
    ASSERT_TRUE(task);
    Rng rng(5);
    std::vector<double> obs(f.obsDim), a(f.nu, 0.0);
    task->reset(rng, obs.data());
    const mjModel* m = task->model();
    const mjData* d = task->data();
    std::string error;
    for (int k = 0; k < 200; ++k) {
      StepResult r;
      ASSERT_TRUE(task->step(a.data(), f.nu, obs.data(), &r, &error)) << error;
      ASSERT_FALSE(r.diverged) << "step " << k << ": " << r.warning;
      for (double v : obs) ASSERT_TRUE(std::isfinite(v)) << "step " << k;
      ASSERT_TRUE(std::isfinite(r.reward)) << "step " << k;
      // Nothing sinks through the floor: every body's centre of mass stays above it (the swimmer
      // floats at z 0, its floor is at -0.1 and nothing collides).
      for (int b = 1; b < m->nbody; ++b) {
        ASSERT_GT(d->xipos[3 * b + 2], -0.01) << "body " << b << " at step " << k;
      }
    }
    // Nothing exploded: bounded velocities after 200 steps of doing nothing.
    for (int i = 0; i < m->nv; ++i) EXPECT_LT(std::fabs(d->qvel[i]), 50.0) << "qvel " << i;
    EXPECT_EQ(warningTotal(d), 0);
  }
}

TEST(LocomotionTasks, ResetNoiseStaysInBoundsWithTheStatedDistribution) {
  for (const auto& f : facts()) {
    if (std::string(f.name) == "humanoidstandup") continue;  // not a LocomotionTask: own test
    SCOPED_TRACE(f.name);
    auto task = makeAs<LocomotionTask>(f.name);
    ASSERT_TRUE(task);
    const LocomotionConfig& c = task->config();
    const mjModel* m = task->model();
    const mjData* d = task->data();
    Rng rng(11);
    std::vector<double> obs(f.obsDim);
    const int n = 2000;
    std::vector<double> qposSum(m->nq, 0), qposSq(m->nq, 0), qvelSum(m->nv, 0), qvelSq(m->nv, 0);
    // A free joint's quaternion gets the noise too, but mj_forward normalizes it in qpos, so its
    // entries are checked for unit norm instead of the bound and left out of the statistics.
    std::vector<bool> quat(m->nq, false);
    if (m->jnt_type[0] == mjJNT_FREE) {
      for (int i = 3; i < 7; ++i) quat[m->jnt_qposadr[0] + i] = true;
    }
    for (int ep = 0; ep < n; ++ep) {
      task->reset(rng, obs.data());
      EXPECT_EQ(task->episodeStep(), 0);
      for (int i = 0; i < m->nq; ++i) {
        if (quat[i]) continue;
        const double e = d->qpos[i] - m->qpos0[i];
        ASSERT_LE(std::fabs(e), c.qposUniform) << "qpos " << i;
        qposSum[i] += e;
        qposSq[i] += e * e;
      }
      for (int i = 0; i < m->nv; ++i) {
        const double e = d->qvel[i];
        if (c.qvelNormal == 0) {
          ASSERT_LE(std::fabs(e), c.qvelUniform) << "qvel " << i;
        }
        qvelSum[i] += e;
        qvelSq[i] += e * e;
      }
    }
    // U(-a, a) has standard deviation a / sqrt(3); the normal part adds in quadrature.
    const double qposStd = c.qposUniform / std::sqrt(3.0);
    const double qvelStd =
        std::sqrt(c.qvelUniform * c.qvelUniform / 3.0 + c.qvelNormal * c.qvelNormal);
    if (m->jnt_type[0] == mjJNT_FREE) {
      const double* q = d->qpos + m->jnt_qposadr[0] + 3;
      EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12);
    }
    for (int i = 0; i < m->nq; ++i) {
      if (quat[i]) continue;
      const double mean = qposSum[i] / n, sd = std::sqrt(qposSq[i] / n - mean * mean);
      EXPECT_NEAR(mean, 0.0, 5 * qposStd / std::sqrt(n)) << "qpos " << i;
      EXPECT_NEAR(sd, qposStd, 0.06 * qposStd) << "qpos " << i;
    }
    for (int i = 0; i < m->nv; ++i) {
      const double mean = qvelSum[i] / n, sd = std::sqrt(qvelSq[i] / n - mean * mean);
      EXPECT_NEAR(mean, 0.0, 5 * qvelStd / std::sqrt(n)) << "qvel " << i;
      EXPECT_NEAR(sd, qvelStd, 0.06 * qvelStd) << "qvel " << i;
    }
  }
}

TEST(LocomotionTasks, NeverTerminatingTasksTruncateAtTheTimeLimit) {
  FailOnMujocoWarning noWarnings;
  for (const char* name : {"swimmer", "halfcheetah"}) {
    SCOPED_TRACE(name);
    auto task = makeAs<MujocoTask>(name);
    ASSERT_TRUE(task);
    Rng rng(3), actions(4);
    const TaskSpec& s = task->spec();
    std::vector<double> obs(s.obsDim), a(s.actDim);
    task->reset(rng, obs.data());
    std::string error;
    for (int k = 0; k < 1000; ++k) {
      for (auto& v : a) v = actions.uniform(-1.0, 1.0);
      StepResult r;
      ASSERT_TRUE(task->step(a.data(), s.actDim, obs.data(), &r, &error)) << error;
      ASSERT_FALSE(r.terminated) << "step " << k;
      ASSERT_EQ(r.truncated, k == 999) << "step " << k;
    }
  }
}

TEST(LocomotionTasks, StateRoundTripResumesTheEpisode) {
  FailOnMujocoWarning noWarnings;
  for (const auto& f : facts()) {
    SCOPED_TRACE(f.name);
    auto task = makeAs<MujocoTask>(f.name);
    ASSERT_TRUE(task);
    runRandom(task.get(), 9, 30);
    const std::vector<double> saved = task->getState();
    std::vector<double> obsA(f.obsDim), obsB(f.obsDim), a(f.nu, 0.3);
    StepResult ra, rb;
    std::string error;
    ASSERT_TRUE(task->step(a.data(), f.nu, obsA.data(), &ra, &error)) << error;
    Rng other(123);
    task->reset(other, obsB.data());  // disturb the state before restoring it
    ASSERT_TRUE(task->setState(saved, &error)) << error;
    ASSERT_TRUE(task->step(a.data(), f.nu, obsB.data(), &rb, &error)) << error;
    // mj_step recomputes everything from the saved state (qpos restored bit for bit, the warm
    // start too), so the next observation is bit-identical, the humanoids' PGS included.
    EXPECT_TRUE(obsA == obsB);
    // Every term, the forward one included: the ant's and the humanoid's read xpos/xipos as
    // MuJoCo leaves them from inside the last step (as the public tasks do), and the state carries
    // that x_before.
    EXPECT_TRUE(ra.terms == rb.terms);
    EXPECT_EQ(ra.reward, rb.reward);
    EXPECT_EQ(ra.terminated, rb.terminated);
    EXPECT_FALSE(task->setState(std::vector<double>(3, 0.0), &error));
  }
}

TEST(LocomotionTasks, RefuseAModelWithOtherJoints) {
  std::string error;
  // The cart-pole has 2 joints and 1 actuator: no locomotion task takes it.
  const std::string cartpole = modelDirectory() + "/cartpole.xml";
  for (const auto& f : facts()) {
    error.clear();
    EXPECT_FALSE(makeTask(f.name, cartpole, &error)) << f.name;
    EXPECT_NE(error.find("nq is 2"), std::string::npos) << error;
  }
  EXPECT_FALSE(makeTask("hopper", "/nonexistent/hopper.xml", &error));
  EXPECT_NE(error.find("/nonexistent/hopper.xml"), std::string::npos) << error;
  // Another model with the same joints and actuators is accepted (what --model is for).
  EXPECT_TRUE(makeTask("halfcheetah", modelDirectory() + "/walker2d.xml", &error)) << error;
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
