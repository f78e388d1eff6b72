#include "e2dc/sim/humanoid_task.h"

#include <algorithm>

namespace e2dc {
namespace sim {

void writeHumanoidObservation(const mjModel* m, const mjData* d, double* obs) {
  const int nb = m->nbody;
  obs = std::copy(d->qpos + 2, d->qpos + m->nq, obs);
  obs = std::copy(d->qvel, d->qvel + m->nv, obs);
  obs = std::copy(d->cinert, d->cinert + 10 * nb, obs);
  obs = std::copy(d->cvel, d->cvel + 6 * nb, obs);
  obs = std::copy(d->qfrc_actuator, d->qfrc_actuator + m->nv, obs);
  std::copy(d->cfrc_ext, d->cfrc_ext + 6 * nb, obs);
}

std::unique_ptr<HumanoidTask> HumanoidTask::create(MjModelPtr model, std::string* error) {
  MujocoSpec spec;
  spec.name = "humanoid";
  spec.nq = 24;
  spec.nv = 23;
  spec.nu = 17;
  spec.obsDim = HumanoidObsLayout::kSize;
  spec.frameSkip = 5;
  LocomotionConfig c;
  c.forwardWeight = kForwardWeight;
  c.controlWeight = kControlWeight;
  c.healthyReward = kHealthyReward;
  c.terminateWhenUnhealthy = true;
  c.qposUniform = kResetNoise;
  c.qvelUniform = kResetNoise;
  std::string why;
  // Construct first: the constructor fills `why`, which acceptTask then reads.
  std::unique_ptr<HumanoidTask> built(new HumanoidTask(spec, c, std::move(model), &why));
  auto task = acceptTask(std::move(built), why, mjJNT_FREE, HumanoidObsLayout::kBodies, error);
  if (!task) return nullptr;
  const mjModel* m = task->model();
  for (int b = 0; b < m->nbody; ++b) task->totalMass_ += m->body_mass[b];
  return task;
}

bool HumanoidTask::isHealthy() const {
  const double z = data()->qpos[2];
  return z > kMinHeight && z < kMaxHeight;
}

double HumanoidTask::forwardPosition() const {
  const mjModel* m = model();
  const mjData* d = data();
  double x = 0.0;
  for (int b = 0; b < m->nbody; ++b) x += m->body_mass[b] * d->xipos[3 * b];
  return x / totalMass_;
}

}  // namespace sim
}  // namespace e2dc
