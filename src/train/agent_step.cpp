#include "e2dc/train/agent_step.h"

#include <algorithm>

namespace e2dc {
namespace train {

bool inWarmup(int64_t decisions, int64_t warmupSteps, uint64_t policyVersion,
              uint64_t learnerUpdates) {
  return decisions < warmupSteps && policyVersion == 0 && learnerUpdates == 0;
}

AgentStep::AgentStep(const rl::LearnerConfig& learner, const rl::ActorConfig& actor)
    : obsDim_(static_cast<size_t>(learner.obsDim)),
      actDim_(static_cast<size_t>(learner.actDim)),
      actor_(learner, actor),
      action_(actDim_) {}

const std::vector<float>& AgentStep::decide(const float* obs, bool warmup, Acting acting,
                                            Rng& rng) {
  if (warmup) {
    decision_ = nullptr;
    for (float& x : action_) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    return action_;
  }
  const rl::Decision& d = acting == Acting::kExplore      ? actor_.act(obs, rng)
                          : acting == Acting::kCandidates ? actor_.actCandidates(obs, rng)
                                                          : actor_.actDeterministic(obs);
  decision_ = &d;
  std::copy(d.action(), d.action() + actDim_, action_.begin());
  return action_;
}

void AgentStep::makeTransition(uint64_t seq, uint64_t episode, uint32_t step, const float* obs,
                               const float* action, const StepOutcome& outcome,
                               uint64_t policyVersion, TransitionRecord* t) const {
  t->seq = seq;
  t->episode = episode;
  t->step = step;
  t->obs.assign(obs, obs + obsDim_);
  t->action.assign(action, action + actDim_);
  t->reward = static_cast<float>(outcome.reward);  // the message's float32
  t->nextObs.assign(outcome.nextObs, outcome.nextObs + obsDim_);
  t->terminal = outcome.terminal;
  t->truncated = outcome.truncated;
  t->policyVersion = policyVersion;
}

}  // namespace train
}  // namespace e2dc
