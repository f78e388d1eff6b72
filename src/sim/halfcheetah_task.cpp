#include "e2dc/sim/halfcheetah_task.h"

namespace e2dc {
namespace sim {

std::unique_ptr<HalfCheetahTask> HalfCheetahTask::create(MjModelPtr model, std::string* error) {
  MujocoSpec spec;
  spec.name = "halfcheetah";
  spec.nq = 9;
  spec.nv = 9;
  spec.nu = 6;
  spec.obsDim = 17;
  spec.frameSkip = 5;
  LocomotionConfig c;
  c.forwardWeight = kForwardWeight;
  c.controlWeight = kControlWeight;
  c.qposSkip = 1;
  c.qposUniform = kQposNoise;
  c.qvelNormal = kQvelNoise;
  std::string why;
  std::unique_ptr<HalfCheetahTask> task(new HalfCheetahTask(spec, c, std::move(model), &why));
  return acceptTask(std::move(task), why, mjJNT_SLIDE, 0, error);
}

}  // namespace sim
}  // namespace e2dc
