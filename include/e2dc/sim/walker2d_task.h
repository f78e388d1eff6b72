// Gym's Walker2d-v4 on models/walker2d.xml: observation qpos[1:] (8) + clip(qvel, -10, 10) (9)
// = 17; reward v_x + 1 - 0.001 * sum(a^2), v_x from qpos[0]. Healthy (strict): height qpos[1] in
// (0.8, 2.0) and angle qpos[2] in (-1, 1); the episode terminates when unhealthy. Reset: qpos0 and
// qvel each + U(-0.005, 0.005).
#pragma once

#include "e2dc/sim/locomotion_task.h"

namespace e2dc {
namespace sim {

class Walker2dTask : public LocomotionTask {
 public:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kControlWeight = 1e-3;
  static constexpr double kQvelClip = 10.0;
  static constexpr double kMinHeight = 0.8;
  static constexpr double kMaxHeight = 2.0;
  static constexpr double kMaxAngle = 1.0;
  static constexpr double kResetNoise = 5e-3;

  // Returns null and fills *error if the model does not have the walker's joints/actuators.
  static std::unique_ptr<Walker2dTask> create(MjModelPtr model, std::string* error);

  bool isHealthy() const override;

 protected:
  using LocomotionTask::LocomotionTask;
};

}  // namespace sim
}  // namespace e2dc
