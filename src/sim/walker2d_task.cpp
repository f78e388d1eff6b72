#include "e2dc/sim/walker2d_task.h"

namespace e2dc {
namespace sim {

std::unique_ptr<Walker2dTask> Walker2dTask::create(MjModelPtr model, std::string* error) {
  MujocoSpec spec;
  spec.name = "walker2d";
  spec.nq = 9;
  spec.nv = 9;
  spec.nu = 6;
  spec.obsDim = 17;
  spec.frameSkip = 4;
  LocomotionConfig c;
  c.forwardWeight = kForwardWeight;
  c.controlWeight = kControlWeight;
  c.healthyReward = kHealthyReward;
  c.terminateWhenUnhealthy = true;
  c.qposSkip = 1;
  c.qvelClip = kQvelClip;
  c.qposUniform = kResetNoise;
  c.qvelUniform = kResetNoise;
  std::string why;
  std::unique_ptr<Walker2dTask> task(new Walker2dTask(spec, c, std::move(model), &why));
  return acceptTask(std::move(task), why, mjJNT_SLIDE, 0, error);
}

bool Walker2dTask::isHealthy() const {
  const double z = data()->qpos[1], angle = data()->qpos[2];
  return z > kMinHeight && z < kMaxHeight && angle > -kMaxAngle && angle < kMaxAngle;
}

}  // namespace sim
}  // namespace e2dc
