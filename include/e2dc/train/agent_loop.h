// The acting side of training, without ROS: what agent_node does with each observation. It
// checks the observation, pairs it with the previous one into a transition for the learner,
// keeps the episode's return, holds the next action while the learner's allowance is used up
// (the throttle), and acts by the agent's step (agent_step.h, the one the single-process trainer
// takes too): uniform-random during warm-up, then by the actor (exploring in train mode;
// deterministic, or the best of L samples by the selection rule, in eval mode).
//
// Warm-up (agent_step.h's rule, on the learner's update count of its last Progress): counts
// decisions, not published transitions, so an agent that publishes nothing still leaves it.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/actor.h"
#include "e2dc/train/agent_step.h"
#include "e2dc/train/settings.h"
#include "e2dc/train/transition.h"
#include "e2dc/util/hmac.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace train {

struct ObservationView {
  uint64_t episode = 0;
  uint32_t step = 0;
  const float* obs = nullptr;
  size_t obsSize = 0;
  const float* applied = nullptr;  // the action the simulator applied (may be empty)
  size_t appliedSize = 0;
  double reward = 0;
  bool terminal = false, truncated = false;
};

struct ActionRecord {
  uint64_t episode = 0, policyVersion = 0;
  uint32_t step = 0;
  std::vector<float> action;
  bool random = false;                     // a warm-up action
  const rl::Decision* decision = nullptr;  // the actor's (null for a warm-up action), valid until
                                           // the next decision
};

// What the learner last said (its Progress message).
struct LearnerProgress {
  uint64_t updates = 0, transitions = 0, allowed = 0;
  bool listed = false;                                           // the learner lists this agent
  uint64_t lastSeq = 0;                                          // ... with this last seq received
  uint64_t agentAllowed = std::numeric_limits<uint64_t>::max();  // ... and its share
  // What an agent not listed may publish before it is (fair_share's share_slack).
  uint64_t newcomerAllowed = std::numeric_limits<uint64_t>::max();
  double received = 0;  // when the message arrived (s, any steady clock)
};

struct ObservationResult {
  bool refused = false;     // bad sizes or values (see *error)
  bool resent = false;      // the same (episode, step) again
  bool transition = false;  // transition() holds a new one to publish
  bool episodeEnded = false;
  double episodeReturn = 0;  // when episodeEnded
};

class AgentLoop {
 public:
  // Throws std::invalid_argument naming what is wrong with the settings.
  explicit AgentLoop(const Settings& s);

  ObservationResult onObservation(const ObservationView& o, std::string* error);
  const TransitionRecord& transition() const { return transition_; }

  // An agent the learner does not list yet counts every transition it published since its last
  // listing as in flight and publishes at most newcomerAllowed of them, so a start-up burst is
  // never refused for running ahead of the others. Transitions unlisted for kUnlistedWait seconds
  // of Progress messages (the learner's loop ran that long without them) are taken as lost.
  static constexpr double kUnlistedWait = 2.0;
  void onProgress(const LearnerProgress& p);
  // Bursts of transitions that were never listed and were taken as lost (see onProgress).
  int64_t lostBursts() const { return lostBursts_; }
  // Whether the learner lets this agent take one more step (always without the throttle).
  // `learnerListening`: the learner's transition subscription is connected.
  bool mayProceed(bool learnerListening) const;
  // Acts on the pending observation when there is one and the throttle allows; else null.
  const ActionRecord* act(bool learnerListening);
  // The answer to the current observation, once act() gave it (for a resent observation).
  const ActionRecord* lastAction() const { return acted_ ? &action_ : nullptr; }

  // The weights to start from, by the settings: weights_file, else <checkpoint>.weights, else (no
  // such file beside the checkpoint, e.g. a trainer's checkpoint) the copy at the checkpoint's
  // front; none without either setting. Version 0 (the initial weights) is taken as version 1,
  // so that the learner's first push of a new run replaces it as usual. False with *error naming
  // the file and why; *from: the file they came from ("" when none is set).
  bool loadInitialWeights(std::string* from, std::string* error);

  // Authenticated mode: weights are taken only with the key's MAC, and transitions carry one.
  void setKey(const Key& key);
  bool authenticated() const { return mac_ != nullptr; }
  // A pushed or pulled snapshot from learner run `runId`: the MAC is checked (with a key), then
  // the version against the run's last one: a push from the current run must be newer, the first
  // from a new run is taken whatever its version (a resumed or fresh learner is not locked out),
  // and one from a run this agent has left behind is refused (a replay).
  bool acceptWeights(const rl::WeightSnapshot& snap, uint64_t runId, const uint8_t* mac,
                     size_t macSize, std::string* error);
  uint64_t runId() const { return runId_; }
  // The MAC of a transition as the learner will see it (the view of the message this agent
  // publishes, src/nodes/conversions.h); zeros without a key.
  Tag signTransition(const TransitionView& t) const;

  // Switches between train and eval acting between two decisions, without reallocating. Eval
  // acts deterministically (or by eval_candidates), publishes no transitions, is not throttled
  // and has no warm-up, whatever `throttle` and `publish_transitions` say; train gives them the
  // values the settings resolve to in train mode (auto: on). A pending observation is kept: the
  // next act() answers it in the new mode.
  void setMode(AgentMode mode);
  AgentMode mode() const { return eval_ ? AgentMode::kEval : AgentMode::kTrain; }
  bool eval() const { return eval_; }
  bool throttled() const { return throttle_; }
  bool publishesTransitions() const { return publish_; }
  bool inWarmup() const;
  // An observation waits for its action (act() returned null: the throttle holds it).
  bool pending() const { return pending_; }
  int64_t decisions() const { return decisions_; }
  int64_t published() const { return seq_; }
  rl::Actor& actor() { return step_.actor(); }
  const rl::Actor& actor() const { return step_.actor(); }
  // The generator of this agent's actions.
  Rng& rng() { return rng_; }
  // How the next decision chooses (the rule its QuantileSummary will name).
  rl::Rule nextRule() const;

 private:
  Settings settings_;
  bool eval_, throttle_, publish_, evalCandidates_;
  AgentStep step_;
  Rng rng_;
  bool haveLast_ = false, acted_ = false, pending_ = false;
  uint64_t lastEpisode_ = 0;
  uint32_t lastStep_ = 0;
  std::vector<float> lastObs_;
  ActionRecord action_;
  TransitionRecord transition_;
  bool haveProgress_ = false;
  LearnerProgress progress_;
  int64_t seq_ = 0, decisions_ = 0;
  // Seqs above this one are in flight while the learner does not list this agent: the last seq
  // it acknowledged while it did (or the seq of a burst taken as lost).
  int64_t unlistedFrom_ = 0;
  double unlistedSince_ = -1;  // when a Progress first showed unlisted transitions in flight
  int64_t lostBursts_ = 0;
  double episodeReturn_ = 0;
  std::unique_ptr<Hmac> mac_;
  uint64_t runId_ = 0;  // 0: the weights came from a file or are the initial ones
  std::vector<uint64_t> pastRuns_;
};

}  // namespace train
}  // namespace e2dc
