// The E2DC learner: twin critics (quantile or scalar) with target copies, a tanh-Gaussian policy
// with a target copy, automatic or fixed temperature, and one gradient step in the DSAC
// reference's order (docs/algorithm.md, "The update"):
//   1 policy sample on s;  2 temperature step;  3 target atoms from K next actions x M fractions;
//   4 critic losses and steps;  5 policy loss through the updated critics;  6 soft target updates.
// All buffers are sized at construction: update() allocates nothing. The twin critics' work runs
// side by side on two threads by twin_pipelines.h; the learner's section of a checkpoint is
// rl/checkpoint.h's (saveLearnerState, loadLearnerState).
//
// Sizes in the comments: B the batch, A the action's and O the observation's dimension, N the
// critic's quantiles per row (1 for a scalar critic), K the target actions per next state and M
// the target quantiles per target action.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/nn/adam.h"
#include "e2dc/rl/config.h"
#include "e2dc/rl/critic.h"
#include "e2dc/rl/gaussian_policy.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/rl/weight_snapshot.h"
#include "e2dc/util/aligned_vector.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace rl {

struct UpdateStats {
  double criticLoss[2] = {0, 0};
  double policyLoss = 0;
  double alphaLoss = 0;
  double alpha = 0;
  double logProb = 0;     // mean log pi(a~|s) of the batch
  double q = 0;           // mean min(Q1, Q2)(s, a~)
  double zStd = 0;        // mean over the batch of the std of Z1's N predicted quantiles
  double targetMean = 0;  // mean target atom
};

// The stages update() counts its time under when the thread's TimeSplit is on
// (util/time_split.h): the index of each stage's slot there.
enum class UpdateStage {
  kNoise,       // drawing the update's random numbers
  kPolicyStep,  // steps 1-2: policy sample, temperature
  kTarget,      // step 3
  kCritics,     // step 4 without the optimizer: both critics' forward, loss, backward
  kPolicyLoss,  // step 5 without the optimizer
  kOptimizers,  // Adam steps and step 6's soft target updates
  kCount
};
const char* updateStageName(UpdateStage s);

template <class T>
class Learner {
 public:
  // All random draws of one update, drawn up front so that each stage is a pure function of them.
  struct Noise {
    AlignedVector<T> policyEps;  // B x A: the policy's Gaussian noise on s (steps 1 and 5)
    AlignedVector<T> targetEps;  // B*K x A: ... on s' (step 3)
    AlignedVector<T> targetTau;  // B*K x M: the target quantiles' fractions
    AlignedVector<T> targetW;    // B*K x M: ... and their weights
    AlignedVector<T> predTau;    // B x N: the critics' predicted fractions (the loss weighs none)
    AlignedVector<T> policyTau;  // B x N: the fractions the policy loss scores at (step 5)
    AlignedVector<T> policyW;    // B x N: ... and their weights
  };

  // Throws std::invalid_argument with validate()'s message for a bad configuration.
  explicit Learner(const LearnerConfig& config);

  const LearnerConfig& config() const { return config_; }
  int64_t updates() const { return updates_; }
  double alpha() const;
  double logAlpha() const { return logAlpha_; }
  void setLogAlpha(double v) { logAlpha_ = v; }
  Rng& rng() { return rng_; }
  const Rng& rng() const { return rng_; }

  // One gradient step; batch.size must equal config().batchSize.
  UpdateStats update(const Batch<T>& batch);

  // --- The stages of update(), public for tests and benchmarks. ---
  void drawNoise(Noise* noise);
  Noise& noise() { return noise_; }
  // Fills targetAtoms() and targetWeights() (B x K*M) with step 3's atoms for temperature alpha.
  void computeTarget(const Batch<T>& batch, const Noise& noise, double alpha);
  const AlignedVector<T>& targetAtoms() const { return targetAtoms_; }
  const AlignedVector<T>& targetWeights() const { return targetAtomWeights_; }
  // Zeroes critic c's gradients, then writes into them the gradient of its loss against the atoms
  // at fractions tauHat (B x N). Returns the loss. *zStd receives the mean spread of its quantiles.
  double criticLossAndGrad(int c, const Batch<T>& batch, const T* tauHat, const T* atoms,
                           const T* atomWeights, double* zStd = nullptr);
  // Zeroes the policy's gradients, then writes into them the gradient of the policy loss through
  // the critics (whose gradients are untouched). *q and *logProb receive batch means.
  double policyLossAndGrad(const T* obs, const T* eps, const T* tauHat, const T* weights,
                           double alpha, double* q = nullptr, double* logProb = nullptr);
  // The temperature loss -mean(log_alpha * (logProb + H_target)) and its gradient.
  double alphaLossAndGrad(const T* logProb, int n, double* grad) const;

  GaussianPolicy<T>& policy() { return *policy_; }
  const GaussianPolicy<T>& policy() const { return *policy_; }
  GaussianPolicy<T>& targetPolicy() { return *targetPolicy_; }
  const GaussianPolicy<T>& targetPolicy() const { return *targetPolicy_; }
  Critic<T>& critic(int c) { return *critic_[c]; }
  const Critic<T>& critic(int c) const { return *critic_[c]; }
  Critic<T>& targetCritic(int c) { return *targetCritic_[c]; }
  const Critic<T>& targetCritic(int c) const { return *targetCritic_[c]; }
  // The optimizers' state and the update count, for the checkpoint (rl/checkpoint.h).
  nn::Adam<T>& policyOptimizer() { return policyOpt_; }
  const nn::Adam<T>& policyOptimizer() const { return policyOpt_; }
  nn::Adam<T>& criticOptimizer(int c) { return criticOpt_[c]; }
  const nn::Adam<T>& criticOptimizer(int c) const { return criticOpt_[c]; }
  nn::Adam<double>& alphaOptimizer() { return alphaOpt_; }
  const nn::Adam<double>& alphaOptimizer() const { return alphaOpt_; }
  void setUpdates(int64_t updates) { updates_ = updates; }
  // Critic::setTileRows() on all four critics.
  void setCriticTileRows(int rows);
  // On (the default): with two threads, the twin critics' independent work runs side by side
  // (twin_pipelines.h). Off, or with any other thread count, one after the other.
  void setTwinPipelines(bool on) { twinPipelines_ = on; }
  bool twinPipelines() const { return twinPipelines_; }

  // policy + both online critics, the weights an agent needs; version = updates().
  WeightSnapshot snapshot() const;

 private:
  void concatSa(const T* obs, const T* act, int rows, T* sa) const;

  LearnerConfig config_;
  int batch_;            // B: transitions per update
  int quantiles_;        // N: the critics' quantiles per row (numQuantiles; 1 for a scalar critic)
  int targetQuantiles_;  // M: target quantiles per target action
  int targetActions_;    // K: target actions drawn per next state
  int obsDim_;           // O
  int actDim_;           // A
  Rng rng_;  // draws the initial weights, then every update's noise (the loop's batches too)
  std::unique_ptr<GaussianPolicy<T>> policy_;
  std::unique_ptr<GaussianPolicy<T>> targetPolicy_;  // Polyak copy, used with targetPolicy
  std::unique_ptr<Critic<T>> critic_[2];
  std::unique_ptr<Critic<T>> targetCritic_[2];  // Polyak copies of critic_
  nn::Adam<T> policyOpt_;
  nn::Adam<T> criticOpt_[2];
  double logAlpha_ = 0;        // log of the temperature alpha
  nn::Adam<double> alphaOpt_;  // steps logAlpha_ (automatic temperature)
  int64_t updates_ = 0;        // gradient steps taken (the weights' version)
  bool twinPipelines_ = true;  // the twin critics may run side by side (twin_pipelines.h)

  // Workspaces, sized at construction; one per critic where the two may run side by side.
  Noise noise_;                           // this update's random draws
  AlignedVector<double> normalUniforms_;  // Rng::normals' workspace
  AlignedVector<T> policyAct_;            // B x A: actions a~ sampled on s (steps 1 and 5)
  AlignedVector<T> policyLogProb_;        // B: log pi(a~|s)
  AlignedVector<T> nextAct_;              // B*K x A: K actions a' for each s' (step 3)
  AlignedVector<T> nextLogProb_;          // B*K: log pi(a'|s')
  AlignedVector<T> targetZ_[2];           // B*K x M: each target critic's quantiles of (s', a')
  AlignedVector<T> targetAtoms_;          // B x K*M: the target atoms
  AlignedVector<T> targetAtomWeights_;    // B x K*M: their weights (fraction widths / K)
  AlignedVector<T> criticSa_[2];          // B x (O+A): the batch's (s, a) rows (step 4)
  AlignedVector<T> criticZ_[2];           // B x N: each critic's predicted quantiles there
  AlignedVector<T> dCriticZ_[2];          // B x N: the loss's gradient in them
  AlignedVector<T> policySa_;             // B x (O+A): the (s, a~) rows (step 5)
  AlignedVector<T> policyZ_[2];           // B x N: each critic's quantiles of (s, a~)
  AlignedVector<T> dPolicyZ_[2];          // B x N: the policy loss's gradient in them
  AlignedVector<T> dPolicySa_[2];         // B x (O+A): ... in the rows, through each critic
  AlignedVector<T> dPolicyAct_;           // B x A: ... in a~, both critics summed
  AlignedVector<T> dPolicyLogProb_;       // B: ... in log pi(a~|s)
};

}  // namespace rl
}  // namespace e2dc
