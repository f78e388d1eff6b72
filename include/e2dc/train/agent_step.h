// One step of an acting agent, as the single-process trainer (trainer.h) and the agent node's
// AgentLoop (agent_loop.h) both take it, so that the two cannot drift: the decision on an
// observation and the transition that observation, the action and the task's answer make.
//
// Warm-up: while the agent has taken fewer than warmup_steps decisions, still acts with the
// initial weights (version 0) and the learner has made no update, each action is actDim uniform
// draws in [-1, 1] and the actor is not called; so an agent restarted or joining a running learner
// does not redo it. After it, the actor decides: exploring (by the selection rule), the best of
// the candidates at the fixed fractions, or deterministically.
#pragma once

#include <cstdint>
#include <vector>

#include "e2dc/rl/actor.h"
#include "e2dc/rl/config.h"
#include "e2dc/train/transition.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace train {

// How the actor decides after warm-up (rl/actor.h: act, actCandidates, actDeterministic).
enum class Acting { kExplore, kCandidates, kDeterministic };

bool inWarmup(int64_t decisions, int64_t warmupSteps, uint64_t policyVersion,
              uint64_t learnerUpdates);

// What the task answered to an action: the transition's second half.
struct StepOutcome {
  const float* nextObs = nullptr;  // obsDim values
  double reward = 0;
  bool terminal = false, truncated = false;
};

class AgentStep {
 public:
  // Uses the learner configuration's dimensions, widths and variant.
  AgentStep(const rl::LearnerConfig& learner, const rl::ActorConfig& actor);

  // The action (actDim values in [-1, 1]) for obs, valid until the next call: uniform draws
  // from rng when `warmup` (decision() is then null), else the actor's decision by `acting`.
  const std::vector<float>& decide(const float* obs, bool warmup, Acting acting, Rng& rng);
  // The actor's decision behind the last action; null for a warm-up action.
  const rl::Decision* decision() const { return decision_; }

  // Fills *t with the transition numbered seq from obs by action to the outcome, taken with
  // weights of policyVersion in step `step` of `episode` (the step of the next observation).
  void makeTransition(uint64_t seq, uint64_t episode, uint32_t step, const float* obs,
                      const float* action, const StepOutcome& outcome, uint64_t policyVersion,
                      TransitionRecord* t) const;

  rl::Actor& actor() { return actor_; }
  const rl::Actor& actor() const { return actor_; }

 private:
  size_t obsDim_, actDim_;
  rl::Actor actor_;
  std::vector<float> action_;               // the last action decided
  const rl::Decision* decision_ = nullptr;  // the actor's behind it (null: warm-up)
};

}  // namespace train
}  // namespace e2dc
