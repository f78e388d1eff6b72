// Helpers shared by the MuJoCo task tests: make a registry task as its concrete type, set a
// known state by hand, read a reward term by name, and fail the test on any MuJoCo warning.
#pragma once

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/mujoco_task.h"

namespace e2dc {
namespace sim {
namespace testing {

// makeTask(name) cast to T; fails the test (and returns null) if either step fails.
template <class T = MujocoTask>
std::unique_ptr<T> makeAs(const std::string& name, const std::string& modelPath = "") {
  std::string error;
  std::unique_ptr<Task> task = makeTask(name, modelPath, &error);
  EXPECT_TRUE(task) << name << ": " << error;
  T* cast = dynamic_cast<T*>(task.get());
  EXPECT_TRUE(cast || !task) << name << " is not the expected task type";
  if (!cast) return nullptr;
  task.release();
  return std::unique_ptr<T>(cast);
}

// Sets qpos/qvel (whole vectors, or a prefix when shorter), recomputes everything the
// observation reads (mj_forward, mj_rnePostConstraint).
inline void setJointState(MujocoTask* task, const std::vector<double>& qpos,
                          const std::vector<double>& qvel) {
  const mjModel* m = task->model();
  mjData* d = task->data();
  for (size_t i = 0; i < qpos.size() && static_cast<int>(i) < m->nq; ++i) d->qpos[i] = qpos[i];
  for (size_t i = 0; i < qvel.size() && static_cast<int>(i) < m->nv; ++i) d->qvel[i] = qvel[i];
  mj_forward(m, d);
  mj_rnePostConstraint(m, d);
}

// The reward term called name of a step of task; fails the test (and returns NaN) when the task
// has no term of that name.
inline double term(const Task& task, const StepResult& r, const std::string& name) {
  const int i = rewardTermIndex(task.spec(), name);
  EXPECT_GE(i, 0) << "task '" << task.spec().name << "' has no reward term '" << name << "'";
  return i >= 0 ? r.terms[i] : std::nan("");
}

// Whether task names a reward term name.
inline bool hasTerm(const Task& task, const std::string& name) {
  return rewardTermIndex(task.spec(), name) >= 0;
}

// The sum of MuJoCo's warning counters in d.
inline int warningTotal(const mjData* d) {
  int n = 0;
  for (int i = 0; i < mjNWARNING; ++i) n += d->warning[i].number;
  return n;
}

// While alive, MuJoCo's warning callback records messages; the destructor fails the test if any
// arrived. Use one per test that steps a simulation.
class FailOnMujocoWarning {
 public:
  FailOnMujocoWarning() {
    messages().clear();
    previous_ = mju_user_warning;
    mju_user_warning = [](const char* msg) { messages().push_back(msg); };
  }
  ~FailOnMujocoWarning() {
    mju_user_warning = previous_;
    for (const auto& msg : messages()) ADD_FAILURE() << "MuJoCo warning: " << msg;
  }
  FailOnMujocoWarning(const FailOnMujocoWarning&) = delete;
  FailOnMujocoWarning& operator=(const FailOnMujocoWarning&) = delete;

 private:
  static std::vector<std::string>& messages() {
    static std::vector<std::string> m;
    return m;
  }
  void (*previous_)(const char*) = nullptr;
};

}  // namespace testing
}  // namespace sim
}  // namespace e2dc
