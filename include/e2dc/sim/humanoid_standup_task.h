// Gym's HumanoidStandup-v4 on models/humanoidstandup.xml (the humanoid lying down, torso at z
// 0.105). Same 376-value observation as HumanoidTask. Reward
//   qpos[2] / timestep - 0.1 * sum(ctrl^2) - min(5e-7 * sum(cfrc_ext^2), 10) + 1
// reported as the reward terms standup, control, healthy (the constant 1) and contact. Never
// terminates. Reset: qpos0 and qvel each + U(-0.01, 0.01).
#pragma once

#include "e2dc/sim/humanoid_task.h"

namespace e2dc {
namespace sim {

class HumanoidStandupTask : public MujocoTask {
 public:
  static constexpr double kControlWeight = 0.1;
  static constexpr double kImpactWeight = 5e-7;
  static constexpr double kImpactMax = 10.0;
  static constexpr double kAliveBonus = 1.0;
  static constexpr double kResetNoise = 0.01;

  // Returns null and fills *error if the model does not have the humanoid's joints/actuators.
  static std::unique_ptr<HumanoidStandupTask> create(MjModelPtr model, std::string* error);

  void observe(double* obs) const override { writeHumanoidObservation(model(), data(), obs); }

 protected:
  using MujocoTask::MujocoTask;
  void applyResetNoise(Rng& rng) override;
  void evaluate(const double* ctrl, StepResult* result) override;
};

}  // namespace sim
}  // namespace e2dc
