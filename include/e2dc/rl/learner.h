// The E2DC learner: twin critics (quantile or scalar) with target copies, a tanh-Gaussian policy
// with a target copy, automatic or fixed temperature, and one gradient step in the DSAC
// reference's order (docs/algorithm.md, "The update"):
//   1 policy sample on s;  2 temperature step;  3 target atoms from K next actions x M fractions;
//   4 critic losses and steps;  5 policy loss through the updated critics;  6 soft target updates.
// All buffers are sized at construction: update() allocates nothing.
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
class ByteWriter;
class ByteReader;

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
    AlignedVector<T> policyEps;  // B x A
    AlignedVector<T> targetEps;  // B*K x A
    AlignedVector<T> targetTau;  // B*K x M
    AlignedVector<T> targetW;    // B*K x M
    AlignedVector<T> predTau;    // B x N
    AlignedVector<T> predW;      // B x N (unused by the loss; kept for symmetry)
    AlignedVector<T> policyTau;  // B x N
    AlignedVector<T> policyW;    // B x N
  };

  // Throws std::invalid_argument with validate()'s message for a bad configuration.
  explicit Learner(const LearnerConfig& config);

  const LearnerConfig& config() const { return config_; }
  int64_t updates() const { return updates_; }
  double alpha() const;
  double logAlpha() const { return logAlpha_; }
  void setLogAlpha(double v) { logAlpha_ = v; }
  Rng& rng() { return rng_; }

  // One gradient step; batch.size must equal config().batchSize.
  UpdateStats update(const Batch<T>& batch);

  // --- The stages of update(), public for tests and benchmarks. ---
  void drawNoise(Noise* noise);
  Noise& noise() { return noise_; }
  // Fills targetAtoms() and targetWeights() (B x K*M) with step 3's atoms for temperature alpha.
  void computeTarget(const Batch<T>& batch, const Noise& noise, double alpha);
  const AlignedVector<T>& targetAtoms() const { return atoms_; }
  const AlignedVector<T>& targetWeights() const { return atomW_; }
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
  Critic<T>& critic(int c) { return *critic_[c]; }
  const Critic<T>& critic(int c) const { return *critic_[c]; }
  Critic<T>& targetCritic(int c) { return *targetCritic_[c]; }
  // Critic::setTileRows() on all four critics.
  void setCriticTileRows(int rows);
  // On (the default): with two threads, the twin critics' independent work (their targets, their
  // losses and gradients, the policy loss's passes) runs side by side, one critic per thread with
  // one-thread products, instead of one after the other with both threads on each product.
  // Off, or with any other thread count, one after the other.
  void setTwinPipelines(bool on) { twinPipelines_ = on; }
  bool twinPipelines() const { return twinPipelines_; }

  // policy + both online critics, the weights an agent needs; version = updates().
  WeightSnapshot snapshot() const;

  // Everything that determines future updates: networks, targets, Adam moments, temperature,
  // counters and the generator. load() refuses a state of another shape, leaving this untouched.
  void save(ByteWriter& w) const;
  // With validateOnly, checks everything and changes nothing.
  bool load(ByteReader& r, std::string* error, bool validateOnly = false);

 private:
  void concatSa(const T* obs, const T* act, int rows, T* sa) const;
  // f(0) and f(1), side by side when twinPipelines_ and two threads, else in order.
  template <class F>
  void forTwins(F&& f);

  LearnerConfig config_;
  int B_, N_, M_, K_, obs_, act_;
  Rng rng_;
  std::unique_ptr<GaussianPolicy<T>> policy_, targetPolicy_;
  std::unique_ptr<Critic<T>> critic_[2], targetCritic_[2];
  nn::Adam<T> policyOpt_, criticOpt_[2];
  double logAlpha_ = 0;
  nn::Adam<double> alphaOpt_;
  int64_t updates_ = 0;
  bool twinPipelines_ = true;

  Noise noise_;
  AlignedVector<T> newAct_, logProb_, nextObsRep_, nextAct_, nextLogProb_, saNext_, zt1_, zt2_;
  AlignedVector<T> atoms_, atomW_, sa_, q1_, q2_, dq1_, dq2_, dSa1_, dSa2_, dAct_, dLogProb_;
  AlignedVector<T> saCritic_[2], pred_[2], dPred_[2];  // per critic: they may run side by side
};

}  // namespace rl
}  // namespace e2dc
