// Gym's Swimmer-v4 on models/swimmer.xml: observation qpos[2:] (3) + qvel (5) = 8; reward
// v_x - 1e-4 * sum(a^2), v_x from qpos[0] (slider1); never terminates. Reset: qpos0 and qvel each
// + U(-0.1, 0.1).
#pragma once

#include "e2dc/sim/locomotion_task.h"

namespace e2dc {
namespace sim {

class SwimmerTask : public LocomotionTask {
 public:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kControlWeight = 1e-4;
  static constexpr double kResetNoise = 0.1;

  // Returns null and fills *error if the model does not have the swimmer's joints/actuators.
  static std::unique_ptr<SwimmerTask> create(MjModelPtr model, std::string* error);

 protected:
  using LocomotionTask::LocomotionTask;
};

}  // namespace sim
}  // namespace e2dc
