#include "e2dc/sim/ant_task.h"

#include <algorithm>
#include <cmath>

namespace e2dc {
namespace sim {

AntTask::AntTask(MujocoSpec spec, LocomotionConfig config, MjModelPtr model, bool contactForces,
                 std::string* error)
    : LocomotionTask(std::move(spec), config, std::move(model), error),
      contactForces_(contactForces) {}

std::unique_ptr<AntTask> AntTask::create(MjModelPtr model, bool contactForces, std::string* error) {
  MujocoSpec spec;
  spec.name = contactForces ? "ant_contact" : "ant";
  spec.nq = 15;
  spec.nv = 14;
  spec.nu = 8;
  spec.obsDim = contactForces ? 27 + 6 * kBodies : 27;
  spec.frameSkip = 5;
  LocomotionConfig c;
  c.forwardWeight = kForwardWeight;
  c.controlWeight = kControlWeight;
  c.healthyReward = kHealthyReward;
  c.terminateWhenUnhealthy = true;
  c.contactCost = contactForces;
  c.qposSkip = 2;
  c.qposUniform = kQposNoise;
  c.qvelNormal = kQvelNoise;
  std::string why;
  // Construct first: the constructor fills `why`, which acceptTask then reads.
  std::unique_ptr<AntTask> built(new AntTask(spec, c, std::move(model), contactForces, &why));
  auto task = acceptTask(std::move(built), why, mjJNT_FREE, contactForces ? kBodies : 0, error);
  if (!task) return nullptr;
  // The forward velocity is the torso's; fall back to the first body if it has another name.
  const int torso = mj_name2id(task->model(), mjOBJ_BODY, "torso");
  task->rootBody_ = torso > 0 ? torso : 1;
  return task;
}

bool AntTask::isHealthy() const {
  const mjModel* m = model();
  const mjData* d = data();
  for (int i = 0; i < m->nq; ++i) {
    if (!std::isfinite(d->qpos[i])) return false;
  }
  for (int i = 0; i < m->nv; ++i) {
    if (!std::isfinite(d->qvel[i])) return false;
  }
  return d->qpos[2] >= kMinHeight && d->qpos[2] <= kMaxHeight;
}

void AntTask::observe(double* obs) const {
  obs = observeJoints(obs);
  if (!contactForces_) return;
  const mjData* d = data();
  for (int i = 0; i < 6 * kBodies; ++i)
    *obs++ = std::clamp(d->cfrc_ext[i], -kContactClip, kContactClip);
}

double AntTask::contactCost() const {
  if (!contactForces_) return 0.0;
  const mjData* d = data();
  double sum = 0.0;
  for (int i = 0; i < 6 * kBodies; ++i) {
    const double f = std::clamp(d->cfrc_ext[i], -kContactClip, kContactClip);
    sum += f * f;
  }
  return kContactWeight * sum;
}

}  // namespace sim
}  // namespace e2dc
