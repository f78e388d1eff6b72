#include "e2dc/sim/cartpole_task.h"

#include <cmath>

namespace e2dc {
namespace sim {

std::unique_ptr<CartPoleTask> CartPoleTask::create(MjModelPtr model, std::string* error) {
  MujocoSpec spec;
  spec.name = "cartpole";
  spec.nq = 2;
  spec.nv = 2;
  spec.nu = 1;
  spec.obsDim = 4;
  spec.frameSkip = 2;
  spec.maxSteps = 1000;
  spec.rewardTerms = {"healthy"};
  std::string why;
  std::unique_ptr<CartPoleTask> task(new CartPoleTask(spec, std::move(model), &why));
  return acceptTask(std::move(task), why, mjJNT_SLIDE, 0, error);
}

void CartPoleTask::observe(double* obs) const {
  const mjData* d = data();
  obs[0] = d->qpos[0];
  obs[1] = d->qpos[1];
  obs[2] = d->qvel[0];
  obs[3] = d->qvel[1];
}

void CartPoleTask::applyResetNoise(Rng& rng) {
  mjData* d = data();
  const mjModel* m = model();
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i] + rng.uniform(-kResetNoise, kResetNoise);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = rng.uniform(-kResetNoise, kResetNoise);
}

void CartPoleTask::evaluate(const double* /*ctrl*/, StepResult* result) {
  const mjData* d = data();
  result->terms[0] = 1.0;  // healthy
  result->terminated = std::fabs(d->qpos[1]) > kMaxAngle;
}

}  // namespace sim
}  // namespace e2dc
