#include "e2dc/sim/humanoid_standup_task.h"

#include <algorithm>

namespace e2dc {
namespace sim {

std::unique_ptr<HumanoidStandupTask> HumanoidStandupTask::create(MjModelPtr model,
                                                                 std::string* error) {
  MujocoSpec spec;
  spec.name = "humanoidstandup";
  spec.nq = 24;
  spec.nv = 23;
  spec.nu = 17;
  spec.obsDim = HumanoidObsLayout::kSize;
  spec.frameSkip = 5;
  spec.rewardTerms = {"standup", "control", "healthy", "contact"};
  std::string why;
  std::unique_ptr<HumanoidStandupTask> task(new HumanoidStandupTask(spec, std::move(model), &why));
  return acceptTask(std::move(task), why, mjJNT_FREE, HumanoidObsLayout::kBodies, error);
}

void HumanoidStandupTask::applyResetNoise(Rng& rng) {
  const mjModel* m = model();
  mjData* d = data();
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i] + rng.uniform(-kResetNoise, kResetNoise);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = rng.uniform(-kResetNoise, kResetNoise);
}

void HumanoidStandupTask::evaluate(const double* ctrl, StepResult* result) {
  const mjModel* m = model();
  const mjData* d = data();
  double ctrlSquared = 0.0;
  for (int i = 0; i < m->nu; ++i) ctrlSquared += ctrl[i] * ctrl[i];
  double impact = 0.0;
  for (int i = 0; i < 6 * m->nbody; ++i) impact += d->cfrc_ext[i] * d->cfrc_ext[i];
  // The public task divides the height by the MuJoCo timestep, not by dt.
  result->terms[0] = d->qpos[2] / m->opt.timestep;                   // standup
  result->terms[1] = -kControlWeight * ctrlSquared;                  // control
  result->terms[2] = kAliveBonus;                                    // healthy
  result->terms[3] = -std::min(kImpactWeight * impact, kImpactMax);  // contact
  result->terminated = false;
}

}  // namespace sim
}  // namespace e2dc
