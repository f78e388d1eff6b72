#include "e2dc/train/agent_loop.h"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/signing.h"
#include "e2dc/rl/weights_file.h"
#include "e2dc/util/check_values.h"

namespace e2dc {
namespace train {

namespace {

const Settings& checked(const Settings& s) {
  std::string error;
  if (!validate(s, kAgentNode, &error)) throw std::invalid_argument(error);
  return s;
}

}  // namespace

AgentLoop::AgentLoop(const Settings& s)
    : settings_(s),
      eval_(s.agent.mode == AgentMode::kEval),
      throttle_(resolve(s.agent.throttle, !eval_)),
      publish_(resolve(s.agent.publishTransitions, !eval_)),
      evalCandidates_(s.agent.evalCandidates),
      step_(checked(s).learner, s.actor) {
  // Networks start from the shared seed (version 0 means the same weights as the learner's);
  // the sampling stream differs per actor.
  rng_.reseed(s.learner.seed * 0x9E3779B97F4A7C15ULL +
              0x1000003ULL * static_cast<uint64_t>(s.agent.actorIndex + 1));
}

bool AgentLoop::loadInitialWeights(std::string* from, std::string* error) {
  const std::string& checkpoint = settings_.loop.checkpoint;
  std::string path = settings_.agent.weightsFile;
  if (path.empty() && !checkpoint.empty()) path = checkpoint + ".weights";
  from->clear();
  if (path.empty()) return true;
  rl::WeightSnapshot snap;
  if (std::ifstream(path).good()) {
    if (!rl::loadWeightsFile(path, &snap, error)) return false;
  } else if (checkpoint.empty()) {
    *error = "weights file '" + path + "' does not exist";
    return false;
  } else {
    if (!rl::loadCheckpointWeights(checkpoint, &snap, error)) return false;
    path = checkpoint;
  }
  if (snap.version == 0) snap.version = 1;
  std::string why;
  if (!step_.actor().loadWeights(snap, &why)) {
    *error = path + ": " + why;
    return false;
  }
  *from = path;
  return true;
}

void AgentLoop::setKey(const Key& key) {
  mac_ = std::make_unique<Hmac>(key);
}

bool AgentLoop::acceptWeights(const rl::WeightSnapshot& snap, uint64_t runId, const uint8_t* mac,
                              size_t macSize, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (mac_ && !tagMatches(rl::signWeights(mac_.get(), runId, snap.version, snap), mac, macSize))
    return fail("not signed with this stack's key (mac of " + std::to_string(macSize) +
                " bytes does not match)");
  if (runId == 0) return fail("run id 0 is reserved for weights read from a file");
  const bool newRun = runId != runId_;
  if (newRun && std::find(pastRuns_.begin(), pastRuns_.end(), runId) != pastRuns_.end())
    return fail("weights of learner run " + std::to_string(runId) +
                ", which this agent has left behind (a replay?)");
  if (!step_.actor().loadWeights(snap, error, /*requireNewer=*/!newRun)) return false;
  if (newRun) {
    if (runId_ != 0) pastRuns_.push_back(runId_);
    if (pastRuns_.size() > 1024) pastRuns_.erase(pastRuns_.begin());
    runId_ = runId;
  }
  return true;
}

Tag AgentLoop::signTransition(const TransitionView& t) const {
  return mac_ ? train::signTransition(mac_.get(), t) : Tag{};
}

void AgentLoop::setMode(AgentMode mode) {
  eval_ = mode == AgentMode::kEval;
  throttle_ = !eval_ && resolve(settings_.agent.throttle, true);
  publish_ = !eval_ && resolve(settings_.agent.publishTransitions, true);
}

rl::Rule AgentLoop::nextRule() const {
  const rl::Rule chosen = rl::ruleOf(step_.actor().config().selection);
  if (eval_) return evalCandidates_ ? chosen : rl::Rule::kDeterministic;
  return chosen;
}

bool AgentLoop::inWarmup() const {
  return !eval_ && train::inWarmup(decisions_, settings_.loop.warmupSteps, step_.actor().version(),
                                   progress_.updates);
}

ObservationResult AgentLoop::onObservation(const ObservationView& o, std::string* error) {
  ObservationResult r;
  const size_t O = static_cast<size_t>(settings_.learner.obsDim);
  const size_t A = static_cast<size_t>(settings_.learner.actDim);
  std::string why = checkValues("observation", o.obs, o.obsSize, O);
  if (why.empty()) why = checkFinite("reward", o.reward);
  if (!why.empty()) {
    if (error) *error = why;
    r.refused = true;
    return r;
  }
  if (haveLast_ && o.episode == lastEpisode_ && o.step == lastStep_) {
    r.resent = true;
    return r;
  }
  const bool applied = checkValues("", o.applied, o.appliedSize, A).empty();
  const bool continues =
      haveLast_ && (acted_ || applied) && o.episode == lastEpisode_ && o.step == lastStep_ + 1;
  if (continues) {
    episodeReturn_ += o.reward;
    if (publish_) {
      StepOutcome outcome;
      outcome.nextObs = o.obs;
      outcome.reward = o.reward;
      outcome.terminal = o.terminal;
      outcome.truncated = o.truncated;
      // The simulator says which action it applied (in realtime mode it may not be ours).
      step_.makeTransition(static_cast<uint64_t>(++seq_), o.episode, o.step, lastObs_.data(),
                           applied ? o.applied : action_.action.data(), outcome,
                           action_.policyVersion, &transition_);
      r.transition = true;
    }
    if (o.terminal || o.truncated) {
      r.episodeEnded = true;
      r.episodeReturn = episodeReturn_;
    }
  } else if (o.step == 0) {
    episodeReturn_ = 0;
  }
  haveLast_ = true;
  lastEpisode_ = o.episode;
  lastStep_ = o.step;
  lastObs_.assign(o.obs, o.obs + O);
  acted_ = false;
  // The episode's last observation needs no action: the simulator resets by itself.
  pending_ = !(o.terminal || o.truncated);
  return r;
}

void AgentLoop::onProgress(const LearnerProgress& p) {
  progress_ = p;
  haveProgress_ = true;
  // The learner has seen seqs of our name beyond any we sent: from this agent before a restart,
  // or from a replayed bag of an earlier run. Counting on from there makes its acknowledgement
  // ours again; else it would acknowledge none of ours until our seq passed its record, and our
  // transitions in flight would count as none.
  if (publish_ && p.listed && p.lastSeq > static_cast<uint64_t>(seq_))
    seq_ = static_cast<int64_t>(p.lastSeq);
  if (p.listed) {
    unlistedFrom_ = static_cast<int64_t>(p.lastSeq);
    unlistedSince_ = -1;
  } else if (seq_ <= unlistedFrom_) {
    unlistedSince_ = -1;
  } else if (unlistedSince_ < 0) {
    unlistedSince_ = p.received;
  } else if (p.received - unlistedSince_ >= kUnlistedWait) {
    // Dropped on the way or refused (max_agents): waiting longer would hold this agent forever.
    unlistedFrom_ = seq_;
    unlistedSince_ = -1;
    ++lostBursts_;
  }
}

bool AgentLoop::mayProceed(bool learnerListening) const {
  if (!throttle_) return true;
  if (!haveProgress_) return false;  // wait for the learner before collecting anything
  // A transition published before the learner's subscription connects would be lost for good.
  if (publish_ && !learnerListening) return false;
  // Transitions on their way to the learner count against the allowance too: for a listed agent
  // those after its last seq received, for one not listed yet all since its last listing.
  const int64_t acked = progress_.listed ? static_cast<int64_t>(progress_.lastSeq) : unlistedFrom_;
  const int64_t inFlight = std::max<int64_t>(0, seq_ - acked);
  // A listed agent may not run further ahead of the others than fair_share lets it, one not
  // listed yet not beyond what the learner takes from a newcomer ...
  if (progress_.listed && static_cast<uint64_t>(seq_) >= progress_.agentAllowed) return false;
  if (!progress_.listed && static_cast<uint64_t>(inFlight) >= progress_.newcomerAllowed)
    return false;
  // ... and all of them together not ahead of the update-to-data ratio.
  return static_cast<int64_t>(progress_.transitions) + inFlight <
         static_cast<int64_t>(progress_.allowed);
}

const ActionRecord* AgentLoop::act(bool learnerListening) {
  if (!pending_ || !mayProceed(learnerListening)) return nullptr;
  pending_ = false;
  ActionRecord& a = action_;
  a.episode = lastEpisode_;
  a.step = lastStep_;
  a.policyVersion = step_.actor().version();
  a.random = inWarmup();
  const Acting acting = !eval_            ? Acting::kExplore
                        : evalCandidates_ ? Acting::kCandidates
                                          : Acting::kDeterministic;
  a.action = step_.decide(lastObs_.data(), a.random, acting, rng_);
  a.decision = step_.decision();
  ++decisions_;
  acted_ = true;
  return &a;
}

}  // namespace train
}  // namespace e2dc
