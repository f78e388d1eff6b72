// Gym's HalfCheetah-v4 on models/halfcheetah.xml: observation qpos[1:] (8) + qvel (9) = 17;
// reward 1.0 * v_x - 0.1 * sum(a^2), v_x from qpos[0] (rootx); never terminates (only the time
// limit ends an episode). Reset: qpos0 + U(-0.1, 0.1), qvel 0.1 * N(0, 1).
#pragma once

#include "e2dc/sim/locomotion_task.h"

namespace e2dc {
namespace sim {

class HalfCheetahTask : public LocomotionTask {
 public:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kControlWeight = 0.1;
  static constexpr double kQposNoise = 0.1;
  static constexpr double kQvelNoise = 0.1;  // standard deviation

  // Returns null and fills *error if the model does not have the half-cheetah's joints/actuators.
  static std::unique_ptr<HalfCheetahTask> create(MjModelPtr model, std::string* error);

 protected:
  using LocomotionTask::LocomotionTask;
};

}  // namespace sim
}  // namespace e2dc
