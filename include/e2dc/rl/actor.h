// The acting side of E2DC, as the agent node and the trainer run it: a policy and both online
// critics (float). An exploring decision follows the actor's selection: one policy sample, or the
// best of L policy samples scored (candidate_selector.h) from min(Z1, Z2) at N fractions (fixed
// midpoints, or drawn per decision): ucb (mean + lambda * std, the paper's), mean or cvar. The
// deterministic decision is tanh(mu). Weights arrive as snapshots and are checked whole before any
// of them is taken. One decision allocates nothing.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/config.h"
#include "e2dc/rl/critic.h"
#include "e2dc/rl/gaussian_policy.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/weight_snapshot.h"

namespace e2dc {
namespace rl {

// How a decision chose its action: the best of L scored candidates (by the rule), one policy
// sample, or the deterministic tanh(mu).
enum class Rule { kUcb, kMean, kCvar, kSample, kDeterministic };
const char* ruleName(Rule r);  // ucb | mean | cvar | sample | deterministic
// The rule a decision by this selection follows.
Rule ruleOf(Selection s);

// One decision and the return distribution of each candidate action.
struct Decision {
  Rule rule = Rule::kSample;
  double lambda = 0;     // what rule ucb scored with; 0 for the other rules
  double riskLevel = 0;  // what rule cvar scored with; 0 for the other rules
  int candidates = 0;    // L (1 for sample and deterministic)
  int quantiles = 0;     // N (0 for a scalar critic)
  int actDim = 0;
  int chosen = 0;                // index of the action taken
  std::vector<float> actions;    // L x actDim, in [-1, 1]
  std::vector<float> mean;       // L
  std::vector<float> stdDev;     // L
  std::vector<float> score;      // L: the rule's score (ucb: mean + lambda * std)
  std::vector<float> values;     // L x N quantiles of min(Z1, Z2), sorted (monotone rearrangement)
  std::vector<float> fractions;  // N, ascending: midpoints (i + 0.5) / N, or this decision's draws
  const float* action() const { return actions.data() + static_cast<size_t>(chosen) * actDim; }
};

class Actor {
 public:
  // Uses the learner configuration's dimensions, widths and variant.
  Actor(const LearnerConfig& learner, const ActorConfig& actor);
  ~Actor();

  const ActorConfig& config() const { return actorConfig_; }
  uint64_t version() const { return version_; }
  // The layout a snapshot must have: policy/..., z1/..., z2/... tensors.
  const std::vector<nn::TensorInfo>& layout() const { return layout_; }

  // Takes a snapshot whose layout, sizes and values are all right and (with requireNewer) whose
  // version is newer than the current one; otherwise refuses it whole with *error naming the
  // problem. requireNewer is false only for the first weights of a new learner run.
  bool loadWeights(const WeightSnapshot& snap, std::string* error, bool requireNewer = true);

  // Copies the learner's current policy and critics directly (the single-process trainer's path,
  // without building a snapshot). The learner must have this actor's configuration.
  void syncFrom(const Learner<float>& learner);

  // Exploring decision for obs by the selection (one sample, or the best of L candidates scored
  // at the configured fractions).
  const Decision& act(const float* obs, Rng& rng);
  // The same choice scored at the fixed fractions (an evaluation that picks among samples, e.g.
  // by CVaR; with selection sample, one policy sample).
  const Decision& actCandidates(const float* obs, Rng& rng);
  // The deterministic policy tanh(mu), with the same per-action summary for that one action.
  const Decision& actDeterministic(const float* obs);

  // Changes how exploring decisions choose, between two decisions and without reallocating.
  // Refuses (changing nothing) what the critic cannot score, naming why.
  bool setSelection(Selection selection, double lambda, double riskLevel, std::string* error);

 private:
  const Decision& decide(const float* obs, Rng& rng, Rule rule, bool drawFractions);
  void summarize(int L, Rule rule, const AlignedVector<float>* embedding);
  void embedFixedFractions();

  LearnerConfig learnerConfig_;
  ActorConfig actorConfig_;
  int obs_, act_, L_, N_;
  std::unique_ptr<GaussianPolicy<float>> policy_;
  std::unique_ptr<Critic<float>> critic_[2];
  uint64_t version_ = 0;
  std::vector<nn::TensorInfo> layout_;
  Decision decision_;
  std::vector<float> fixedFractions_;
  // Tau embeddings of the fixed fractions (per critic) and of the fractions drawn per decision.
  AlignedVector<float> obsRep_, eps_, logProb_, sa_, z1_, z2_, emb_[2], drawnEmb_[2];
};

}  // namespace rl
}  // namespace e2dc
