#include "e2dc/sim/locomotion_task.h"

#include <algorithm>

namespace e2dc {
namespace sim {

namespace {

MujocoSpec withRewardTerms(MujocoSpec spec, const LocomotionConfig& c) {
  spec.rewardTerms = {"forward", "control"};
  if (c.healthyReward != 0.0) spec.rewardTerms.push_back("healthy");
  if (c.contactCost) spec.rewardTerms.push_back("contact");
  return spec;
}

}  // namespace

LocomotionTask::LocomotionTask(MujocoSpec spec, LocomotionConfig config, MjModelPtr model,
                               std::string* error)
    : MujocoTask(withRewardTerms(std::move(spec), config), std::move(model), error),
      config_(config) {
  healthyTerm_ = rewardTermIndex(this->spec(), "healthy");
  contactTerm_ = rewardTermIndex(this->spec(), "contact");
}

double* LocomotionTask::observeJoints(double* obs) const {
  const mjModel* m = model();
  const mjData* d = data();
  obs = std::copy(d->qpos + config_.qposSkip, d->qpos + m->nq, obs);
  if (config_.qvelClip > 0.0) {
    const double c = config_.qvelClip;
    for (int i = 0; i < m->nv; ++i) *obs++ = std::clamp(d->qvel[i], -c, c);
  } else {
    obs = std::copy(d->qvel, d->qvel + m->nv, obs);
  }
  return obs;
}

void LocomotionTask::observe(double* obs) const {
  observeJoints(obs);
}

void LocomotionTask::applyResetNoise(Rng& rng) {
  haveAnchor_ = false;
  const mjModel* m = model();
  mjData* d = data();
  // qpos first, then qvel, each in index order, so a seed fixes the whole initial state.
  for (int i = 0; i < m->nq; ++i) {
    d->qpos[i] = m->qpos0[i];
    if (config_.qposUniform > 0)
      d->qpos[i] += rng.uniform(-config_.qposUniform, config_.qposUniform);
  }
  for (int i = 0; i < m->nv; ++i) {
    d->qvel[i] = 0.0;
    if (config_.qvelUniform > 0)
      d->qvel[i] += rng.uniform(-config_.qvelUniform, config_.qvelUniform);
    if (config_.qvelNormal > 0) d->qvel[i] += config_.qvelNormal * rng.normal();
  }
}

void LocomotionTask::evaluate(const double* ctrl, StepResult* result) {
  const double velocity = (forwardPosition() - xBefore_) / spec().dt;
  double ctrlSquared = 0.0;
  for (int i = 0; i < mujocoSpec().nu; ++i) ctrlSquared += ctrl[i] * ctrl[i];
  const bool healthy = isHealthy();
  result->terms[0] = config_.forwardWeight * velocity;
  result->terms[1] = -config_.controlWeight * ctrlSquared;
  // With termination on, the bonus is paid on every step, the terminal one included.
  if (healthyTerm_ >= 0)
    result->terms[healthyTerm_] =
        (healthy || config_.terminateWhenUnhealthy) ? config_.healthyReward : 0.0;
  if (contactTerm_ >= 0) result->terms[contactTerm_] = -contactCost();
  result->terminated = config_.terminateWhenUnhealthy && !healthy;
}

}  // namespace sim
}  // namespace e2dc
