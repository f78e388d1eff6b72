// Gym's Hopper-v4 on models/hopper.xml: observation qpos[1:] (5) + clip(qvel, -10, 10) (6) = 11;
// reward v_x + 1 - 0.001 * sum(a^2), v_x from qpos[0]. Healthy (all strict): every value of
// qpos[2:] and qvel in (-100, 100), height qpos[1] > 0.7, angle qpos[2] in (-0.2, 0.2); the episode
// terminates when unhealthy. Reset: qpos0 and qvel each + U(-0.005, 0.005).
#pragma once

#include "e2dc/sim/locomotion_task.h"

namespace e2dc {
namespace sim {

class HopperTask : public LocomotionTask {
 public:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kControlWeight = 1e-3;
  static constexpr double kQvelClip = 10.0;
  static constexpr double kStateLimit = 100.0;  // |qpos[2:]|, |qvel| < this
  static constexpr double kMinHeight = 0.7;
  static constexpr double kMaxAngle = 0.2;
  static constexpr double kResetNoise = 5e-3;

  // Returns null and fills *error if the model does not have the hopper's joints/actuators.
  static std::unique_ptr<HopperTask> create(MjModelPtr model, std::string* error);

  bool isHealthy() const override;

 protected:
  using LocomotionTask::LocomotionTask;
};

}  // namespace sim
}  // namespace e2dc
