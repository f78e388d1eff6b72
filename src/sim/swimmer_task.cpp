#include "e2dc/sim/swimmer_task.h"

namespace e2dc {
namespace sim {

std::unique_ptr<SwimmerTask> SwimmerTask::create(MjModelPtr model, std::string* error) {
  MujocoSpec spec;
  spec.name = "swimmer";
  spec.nq = 5;
  spec.nv = 5;
  spec.nu = 2;
  spec.obsDim = 8;
  spec.frameSkip = 4;
  LocomotionConfig c;
  c.forwardWeight = kForwardWeight;
  c.controlWeight = kControlWeight;
  c.qposSkip = 2;
  c.qposUniform = kResetNoise;
  c.qvelUniform = kResetNoise;
  std::string why;
  std::unique_ptr<SwimmerTask> task(new SwimmerTask(spec, c, std::move(model), &why));
  return acceptTask(std::move(task), why, mjJNT_SLIDE, 0, error);
}

}  // namespace sim
}  // namespace e2dc
