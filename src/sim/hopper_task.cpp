#include "e2dc/sim/hopper_task.h"

namespace e2dc {
namespace sim {

std::unique_ptr<HopperTask> HopperTask::create(MjModelPtr model, std::string* error) {
  MujocoSpec spec;
  spec.name = "hopper";
  spec.nq = 6;
  spec.nv = 6;
  spec.nu = 3;
  spec.obsDim = 11;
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
  std::unique_ptr<HopperTask> task(new HopperTask(spec, c, std::move(model), &why));
  return acceptTask(std::move(task), why, mjJNT_SLIDE, 0, error);
}

bool HopperTask::isHealthy() const {
  const mjModel* m = model();
  const mjData* d = data();
  // Written as !(inside) so that a NaN counts as unhealthy.
  auto inside = [](double v, double lo, double hi) { return v > lo && v < hi; };
  for (int i = 2; i < m->nq; ++i) {
    if (!inside(d->qpos[i], -kStateLimit, kStateLimit)) return false;
  }
  for (int i = 0; i < m->nv; ++i) {
    if (!inside(d->qvel[i], -kStateLimit, kStateLimit)) return false;
  }
  return d->qpos[1] > kMinHeight && inside(d->qpos[2], -kMaxAngle, kMaxAngle);
}

}  // namespace sim
}  // namespace e2dc
