// The shared logic of the Gym-style locomotion tasks: reward = forward velocity (weighted) +
// healthy bonus - control cost - contact cost, reported as the reward terms forward, control,
// healthy (where the task pays a bonus) and contact (where it has a contact cost), in that order;
// termination when unhealthy (where enabled), and
// reset noise on qpos/qvel. The default observation is qpos[qposSkip:] followed by qvel (clipped
// to +-qvelClip when set); the default forward coordinate is qpos[0]. Concrete tasks supply the
// health rule and, where they differ, the observation and the forward coordinate.
#pragma once

#include "e2dc/sim/mujoco_task.h"

namespace e2dc {
namespace sim {

struct LocomotionConfig {
  double forwardWeight = 1.0;  // reward per m/s of forward velocity
  double controlWeight = 0.0;  // cost per unit of sum(ctrl^2)
  double healthyReward = 0.0;  // bonus per step (every step when terminateWhenUnhealthy)
  bool terminateWhenUnhealthy = false;
  bool contactCost = false;  // the task has a contact cost (contactCost()) and its reward term
  int qposSkip = 1;          // leading qpos entries left out of the observation
  double qvelClip = 0.0;     // > 0: observed qvel is clipped to [-qvelClip, qvelClip]
  double qposUniform = 0.0;  // reset: qpos0 + U(-qposUniform, qposUniform)
  double qvelUniform = 0.0;  // reset: qvel + U(-qvelUniform, qvelUniform)
  double qvelNormal = 0.0;   // reset: qvel + qvelNormal * N(0, 1) (added after the uniform part)
};

class LocomotionTask : public MujocoTask {
 public:
  const LocomotionConfig& config() const { return config_; }

  // Whether the current state is healthy (the tasks without a health rule always are).
  virtual bool isHealthy() const { return true; }

  // The x coordinate whose change over one step, divided by dt, is the forward velocity.
  virtual double forwardPosition() const { return data()->qpos[0]; }

  // qpos[qposSkip:] then qvel (clipped when configured).
  void observe(double* obs) const override;

 protected:
  // Adds the reward-term names the config implies to spec.
  LocomotionTask(MujocoSpec spec, LocomotionConfig config, MjModelPtr model, std::string* error);

  // The contact cost (>= 0) of the current state; tasks without one return 0.
  virtual double contactCost() const { return 0.0; }

  // Writes qpos[qposSkip:] and qvel into obs; returns the position after them.
  double* observeJoints(double* obs) const;

  void applyResetNoise(Rng& rng) override;
  void beforeStep() override {
    xBefore_ = haveAnchor_ ? anchor_ : forwardPosition();
    haveAnchor_ = false;
  }
  double stepAnchor() const override { return forwardPosition(); }
  void restoreStepAnchor(double value) override {
    anchor_ = value;
    haveAnchor_ = true;
  }
  void evaluate(const double* ctrl, StepResult* result) override;

 private:
  LocomotionConfig config_;
  int healthyTerm_ = -1, contactTerm_ = -1;  // their indices in the reward terms (-1: none)
  double xBefore_ = 0.0;
  double anchor_ = 0.0;  // forwardPosition() as it was when the restored state was saved
  bool haveAnchor_ = false;
};

}  // namespace sim
}  // namespace e2dc
