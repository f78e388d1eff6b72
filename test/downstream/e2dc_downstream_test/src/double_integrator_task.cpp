// A task from another package: a cart on a rail, driven by a force, that must stop at a target.
// Built as a shared library that registers the task when loaded, so that e2dc's programs run it
// by name:
//   e2dc_train --task_library <devel>/lib/libe2dc_downstream_tasks.so --task double_integrator
//   e2dc_task_info --task_library <that path> --task double_integrator
// The whole task is this file: a sim::Task and one sim::TaskRegistrar (docs/simulators.md).
//
// State: position x (m), velocity v (m/s), target g (m). Observation [x - g, v, g]. Action: one
// value in [-1, 1], an acceleration of kAccel * a. Each 0.05 s step the velocity, then the position
// is integrated (semi-implicit Euler). Reward terms: closeness = 1 - min(|x - g|, 1) (in [0, 1])
// and effort = -0.1 * a^2. The episode terminates when the cart leaves the rail (|x| > 2: no more
// reward follows, so a policy learns to stay on it) and is truncated after 200 steps. Reset: x and
// g uniform in [-1, 1], v = 0.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/task_registry.h"

namespace {

using e2dc::sim::StepResult;
using e2dc::sim::TaskSpec;

class DoubleIntegratorTask : public e2dc::sim::Task {
 public:
  static constexpr double kDt = 0.05;     // s per step
  static constexpr double kAccel = 2.0;   // m/s^2 at |a| = 1
  static constexpr double kRail = 2.0;    // |x| beyond this ends the episode
  static constexpr double kEffort = 0.1;  // cost per a^2

  DoubleIntegratorTask() {
    spec_.name = "double_integrator";
    spec_.obsDim = 3;
    spec_.actDim = 1;
    spec_.dt = kDt;
    spec_.maxSteps = 200;
    spec_.rewardTerms = {"closeness", "effort"};
  }

  const TaskSpec& spec() const override { return spec_; }

  void reset(e2dc::Rng& rng, double* obs) override {
    x_ = rng.uniform(-1.0, 1.0);
    g_ = rng.uniform(-1.0, 1.0);
    v_ = 0.0;
    step_ = 0;
    observe(obs);
  }

  bool step(const double* action, int actDim, double* obs, StepResult* result,
            std::string* error) override {
    if (!e2dc::sim::checkAction(spec_, action, actDim, error)) return false;
    const double a = std::clamp(action[0], -1.0, 1.0);
    v_ += kAccel * a * kDt;
    x_ += v_ * kDt;
    ++step_;
    *result = StepResult();
    result->terms[0] = 1.0 - std::min(std::fabs(x_ - g_), 1.0);
    result->terms[1] = -kEffort * a * a;
    result->reward = result->terms[0] + result->terms[1];
    result->terminated = std::fabs(x_) > kRail;
    result->truncated = !result->terminated && step_ >= spec_.maxSteps;
    observe(obs);
    return true;
  }

  void observe(double* obs) const override {
    obs[0] = x_ - g_;
    obs[1] = v_;
    obs[2] = g_;
  }

  int episodeStep() const override { return step_; }

  void rootPose(double pos[3], double quat[4]) const override {
    pos[0] = x_;
    pos[1] = pos[2] = 0.0;
    quat[0] = 1.0;
    quat[1] = quat[2] = quat[3] = 0.0;
  }

  std::vector<double> getState() const override { return {x_, v_, g_, double(step_)}; }

  bool setState(const std::vector<double>& s, std::string* error) override {
    if (s.size() != 4) {
      if (error)
        *error = "task state has " + std::to_string(s.size()) + " values, task '" + spec_.name +
                 "' needs 4";
      return false;
    }
    for (double v : s) {
      if (!std::isfinite(v)) {
        if (error) *error = "task state of '" + spec_.name + "' has a non-finite value";
        return false;
      }
    }
    x_ = s[0], v_ = s[1], g_ = s[2], step_ = static_cast<int>(s[3]);
    return true;
  }

  std::vector<std::pair<std::string, std::string>> details() const override {
    return {{"engine", "closed form (semi-implicit Euler)"}};
  }

 private:
  TaskSpec spec_;
  double x_ = 0.0, v_ = 0.0, g_ = 0.0;
  int step_ = 0;
};

// Registered when the library is loaded. It reads no model file (the empty modelFile).
const e2dc::sim::TaskRegistrar kRegistrar(
    {"double_integrator", 3, 1, "", "downstream example: stop a cart at a target (no engine)"},
    [](const std::string& /*modelPath*/, std::string* /*error*/)
        -> std::unique_ptr<e2dc::sim::Task> { return std::make_unique<DoubleIntegratorTask>(); });

}  // namespace
