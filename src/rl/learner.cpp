#include "e2dc/rl/learner.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "e2dc/rl/fractions.h"
#include "e2dc/rl/quantile_critic.h"
#include "e2dc/rl/quantile_loss.h"
#include "e2dc/rl/scalar_critic.h"
#include "e2dc/rl/twin_pipelines.h"
#include "e2dc/util/time_split.h"

namespace e2dc {
namespace rl {

namespace {

template <class T>
std::unique_ptr<Critic<T>> makeCritic(const LearnerConfig& c, int maxBase, int maxRows) {
  if (isDistributional(c.variant)) {
    return std::make_unique<QuantileCritic<T>>(c.obsDim, c.actDim, c.hidden, c.embedDim, maxBase,
                                               maxRows);
  }
  return std::make_unique<ScalarCritic<T>>(c.obsDim, c.actDim, c.hidden, maxBase);
}

const LearnerConfig& checked(const LearnerConfig& c) {
  std::string error;
  if (!validate(c, &error)) throw std::invalid_argument("learner configuration: " + error);
  return c;
}

int stage(UpdateStage s) {
  return static_cast<int>(s);
}

}  // namespace

const char* updateStageName(UpdateStage s) {
  switch (s) {
    case UpdateStage::kNoise:
      return "noise";
    case UpdateStage::kPolicyStep:
      return "policy sample";
    case UpdateStage::kTarget:
      return "target";
    case UpdateStage::kCritics:
      return "critics";
    case UpdateStage::kPolicyLoss:
      return "policy loss";
    case UpdateStage::kOptimizers:
      return "optimizers";
    case UpdateStage::kCount:
      break;
  }
  return "?";
}

template <class T>
Learner<T>::Learner(const LearnerConfig& config)
    : config_(checked(config)),
      batch_(config.batchSize),
      quantiles_(isDistributional(config.variant) ? config.numQuantiles : 1),
      targetQuantiles_(config.targetQuantiles),
      targetActions_(config.targetActions),
      obsDim_(config.obsDim),
      actDim_(config.actDim),
      rng_(config.seed) {
  const int BK = batch_ * targetActions_;
  policy_ = std::make_unique<GaussianPolicy<T>>(obsDim_, actDim_, config.hidden, batch_);
  targetPolicy_ = std::make_unique<GaussianPolicy<T>>(obsDim_, actDim_, config.hidden, batch_);
  for (int c = 0; c < 2; ++c) {
    critic_[c] = makeCritic<T>(config, batch_, batch_ * quantiles_);
    targetCritic_[c] = makeCritic<T>(config, BK, BK * targetQuantiles_);
  }
  // bfloat16: the large float products of every network take bf16 copies of their operands.
  for (auto* p : {&policy_->params(), &targetPolicy_->params(), &critic_[0]->params(),
                  &critic_[1]->params(), &targetCritic_[0]->params(), &targetCritic_[1]->params()})
    p->setPrecision(config.precision);
  for (int c = 0; c < 2; ++c) targetCritic_[c]->prepareRepeated(batch_, targetActions_);
  // Initialise in a fixed order from the seed, then copy into the targets.
  policy_->init(rng_);
  for (int c = 0; c < 2; ++c) critic_[c]->init(rng_);
  targetPolicy_->params().copyFrom(policy_->params());
  for (int c = 0; c < 2; ++c) targetCritic_[c]->params().copyFrom(critic_[c]->params());

  nn::AdamConfig pa, ca, aa;
  pa.lr = config.policyLr;
  ca.lr = config.criticLr;
  aa.lr = config.alphaLr;
  policyOpt_ = nn::Adam<T>(policy_->params().size(), pa);
  for (int c = 0; c < 2; ++c) criticOpt_[c] = nn::Adam<T>(critic_[c]->params().size(), ca);
  alphaOpt_ = nn::Adam<double>(1, aa);
  logAlpha_ = std::log(config.autoAlpha ? config.initialAlpha : config.alpha);

  const size_t B = batch_, N = quantiles_, M = targetQuantiles_, K = targetActions_, A = actDim_,
               O = obsDim_;
  noise_.policyEps.resize(B * A);
  noise_.targetEps.resize(B * K * A);
  normalUniforms_.resize(std::max(B * A, B * K * A) + 1);
  noise_.targetTau.resize(B * K * M);
  noise_.targetW.resize(B * K * M);
  noise_.predTau.resize(B * N);
  noise_.policyTau.resize(B * N);
  noise_.policyW.resize(B * N);
  policyAct_.resize(B * A);
  policyLogProb_.resize(B);
  nextAct_.resize(B * K * A);
  nextLogProb_.resize(B * K);
  targetAtoms_.resize(B * K * M);
  targetAtomWeights_.resize(B * K * M);
  policySa_.resize(B * (O + A));
  for (int c = 0; c < 2; ++c) {
    targetZ_[c].resize(B * K * M);
    criticSa_[c].resize(B * (O + A));
    criticZ_[c].resize(B * N);
    dCriticZ_[c].resize(B * N);
    policyZ_[c].resize(B * N);
    dPolicyZ_[c].resize(B * N);
    dPolicySa_[c].resize(B * (O + A));
  }
  dPolicyAct_.resize(B * A);
  dPolicyLogProb_.resize(B);
}

template <class T>
double Learner<T>::alpha() const {
  return std::exp(logAlpha_);
}

template <class T>
void Learner<T>::concatSa(const T* obs, const T* act, int rows, T* sa) const {
  const int O = obsDim_, A = actDim_, D = O + A;
  for (int r = 0; r < rows; ++r) {
    std::copy(obs + static_cast<size_t>(r) * O, obs + static_cast<size_t>(r + 1) * O,
              sa + static_cast<size_t>(r) * D);
    std::copy(act + static_cast<size_t>(r) * A, act + static_cast<size_t>(r + 1) * A,
              sa + static_cast<size_t>(r) * D + O);
  }
}

template <class T>
void Learner<T>::drawNoise(Noise* n) {
  const int B = batch_, N = quantiles_;
  rng_.normals(n->policyEps.data(), n->policyEps.size(), normalUniforms_.data());
  rng_.normals(n->targetEps.data(), n->targetEps.size(), normalUniforms_.data());
  sampleFractions(config_.fractions, B * targetActions_, targetQuantiles_, rng_,
                  n->targetTau.data(), n->targetW.data());
  sampleFractions<T>(config_.fractions, B, N, rng_, n->predTau.data(), nullptr);
  sampleFractions(config_.fractions, B, N, rng_, n->policyTau.data(), n->policyW.data());
}

template <class T>
void Learner<T>::computeTarget(const Batch<T>& batch, const Noise& noise, double alpha) {
  const int B = batch_, K = targetActions_, M = targetQuantiles_;
  // K actions per next state: the policy's trunk and the critics' state part run once per state.
  GaussianPolicy<T>& next = config_.targetPolicy ? *targetPolicy_ : *policy_;
  next.sampleRepeated(batch.nextObs, noise.targetEps.data(), B, K, nextAct_.data(),
                      nextLogProb_.data());
  forTwins(twinPipelines_, [&](int c) {
    targetCritic_[c]->evaluateRepeated(batch.nextObs, nextAct_.data(), B, K, noise.targetTau.data(),
                                       M, targetZ_[c].data());
  });
  const T g = static_cast<T>(config_.gamma), a = static_cast<T>(alpha);
  const T invK = T(1) / T(K);
  for (int b = 0; b < B; ++b) {
    const T discount = g * (T(1) - batch.terminal[b]);
    for (int k = 0; k < K; ++k) {
      const size_t bk = static_cast<size_t>(b) * K + k;
      const T entropy = a * nextLogProb_[bk];
      for (int j = 0; j < M; ++j) {
        const size_t i = bk * M + j;
        targetAtoms_[i] =
            batch.reward[b] + discount * (std::min(targetZ_[0][i], targetZ_[1][i]) - entropy);
        targetAtomWeights_[i] = noise.targetW[i] * invK;
      }
    }
  }
}

template <class T>
double Learner<T>::criticLossAndGrad(int c, const Batch<T>& batch, const T* tauHat, const T* atoms,
                                     const T* atomWeights, double* zStd) {
  const int B = batch_, N = quantiles_;
  Critic<T>& critic = *critic_[c];
  critic.params().zeroGrad();
  T* sa = criticSa_[c].data();
  T* pred = criticZ_[c].data();
  T* dPred = dCriticZ_[c].data();
  concatSa(batch.obs, batch.action, B, sa);
  critic.forward(sa, tauHat, B, N, pred);
  const int A = targetActions_ * targetQuantiles_;  // atoms per row
  double loss;
  if (critic.isQuantile()) {
    loss = quantileHuberLoss(pred, tauHat, B, N, atoms, atomWeights, A,
                             static_cast<T>(config_.huberKappa), dPred);
  } else {
    loss = weightedSquaredLoss(pred, B, atoms, atomWeights, A, dPred);
  }
  if (zStd) {
    double s = 0;
    for (int b = 0; b < B; ++b) {
      const T* z = pred + static_cast<size_t>(b) * N;
      double m = 0, v = 0;
      for (int n = 0; n < N; ++n) m += z[n];
      m /= N;
      for (int n = 0; n < N; ++n) v += (z[n] - m) * (z[n] - m);
      s += std::sqrt(v / N);
    }
    *zStd = s / B;
  }
  critic.backward(dPred, true, nullptr);
  return loss;
}

template <class T>
double Learner<T>::policyLossAndGrad(const T* obs, const T* eps, const T* tauHat, const T* weights,
                                     double alpha, double* qMean, double* logProbMean) {
  const int B = batch_, N = quantiles_;
  policy_->params().zeroGrad();
  policy_->sample(obs, eps, B, policyAct_.data(), policyLogProb_.data());
  concatSa(obs, policyAct_.data(), B, policySa_.data());
  forTwins(twinPipelines_,
           [&](int c) { critic_[c]->forward(policySa_.data(), tauHat, B, N, policyZ_[c].data()); });
  const T a = static_cast<T>(alpha);
  const T invB = T(1) / T(B);
  const T* z1 = policyZ_[0].data();
  const T* z2 = policyZ_[1].data();
  T* dz1 = dPolicyZ_[0].data();
  T* dz2 = dPolicyZ_[1].data();
  double loss = 0, qSum = 0, lpSum = 0;
  for (int b = 0; b < B; ++b) {
    const size_t o = static_cast<size_t>(b) * N;
    T Q1 = 0, Q2 = 0;
    for (int n = 0; n < N; ++n) {
      Q1 += weights[o + n] * z1[o + n];
      Q2 += weights[o + n] * z2[o + n];
    }
    const bool first = Q1 <= Q2;
    const T Q = first ? Q1 : Q2;
    loss += static_cast<double>(a * policyLogProb_[b] - Q);
    qSum += Q;
    lpSum += policyLogProb_[b];
    for (int n = 0; n < N; ++n) {
      dz1[o + n] = first ? -invB * weights[o + n] : T(0);
      dz2[o + n] = first ? T(0) : -invB * weights[o + n];
    }
    dPolicyLogProb_[b] = a * invB;
  }
  // dQ/da through both critics (no critic gradients), then into the policy.
  forTwins(twinPipelines_,
           [&](int c) { critic_[c]->backward(dPolicyZ_[c].data(), false, dPolicySa_[c].data()); });
  const int O = obsDim_, A = actDim_, D = O + A;
  for (int b = 0; b < B; ++b)
    for (int d = 0; d < A; ++d) {
      const size_t i = static_cast<size_t>(b) * D + O + d;
      dPolicyAct_[static_cast<size_t>(b) * A + d] = dPolicySa_[0][i] + dPolicySa_[1][i];
    }
  policy_->backward(dPolicyAct_.data(), dPolicyLogProb_.data(), B);
  if (qMean) *qMean = qSum / B;
  if (logProbMean) *logProbMean = lpSum / B;
  return loss / B;
}

template <class T>
double Learner<T>::alphaLossAndGrad(const T* logProb, int n, double* grad) const {
  const double h = targetEntropyOf(config_);
  double mean = 0;
  for (int i = 0; i < n; ++i) mean += static_cast<double>(logProb[i]) + h;
  mean /= n;
  if (config_.temperatureLoss == TemperatureLoss::kSac) {
    if (grad) *grad = -mean;
    return -logAlpha_ * mean;
  }
  const double a = std::exp(logAlpha_);
  if (grad) *grad = -a * mean;
  return -a * mean;
}

template <class T>
UpdateStats Learner<T>::update(const Batch<T>& batch) {
  if (batch.size != batch_)
    throw std::invalid_argument("Learner::update: batch of " + std::to_string(batch.size) +
                                ", configured " + std::to_string(batch_));
  static_assert(static_cast<int>(UpdateStage::kCount) <= TimeSplit::kMaxStages, "stage slots");
  UpdateStats st;
  {
    StageTimer t(stage(UpdateStage::kNoise));
    drawNoise(&noise_);
  }
  // 1-2: policy sample on s, then the temperature step with log pi held constant.
  {
    StageTimer t(stage(UpdateStage::kPolicyStep));
    policy_->sample(batch.obs, noise_.policyEps.data(), batch_, policyAct_.data(),
                    policyLogProb_.data());
    if (config_.autoAlpha) {
      double g = 0;
      st.alphaLoss = alphaLossAndGrad(policyLogProb_.data(), batch_, &g);
      alphaOpt_.step(&logAlpha_, &g);
    }
  }
  const double a = alpha();
  st.alpha = a;
  // 3: target atoms from the target networks.
  {
    StageTimer t(stage(UpdateStage::kTarget));
    computeTarget(batch, noise_, a);
    double tm = 0;
    for (T v : targetAtoms_) tm += v;
    st.targetMean = tm / targetAtoms_.size();
  }
  // 4: both critics against the same atoms and fractions (neither loss depends on the other
  // critic's parameters), then each stepped.
  {
    StageTimer t(stage(UpdateStage::kCritics));
    forTwins(twinPipelines_, [&](int c) {
      st.criticLoss[c] = criticLossAndGrad(c, batch, noise_.predTau.data(), targetAtoms_.data(),
                                           targetAtomWeights_.data(), c == 0 ? &st.zStd : nullptr);
    });
  }
  {
    StageTimer t(stage(UpdateStage::kOptimizers));
    forTwins(twinPipelines_, [&](int c) {
      criticOpt_[c].step(critic_[c]->params().value(), critic_[c]->params().grad());
    });
  }
  // 5: policy through the updated critics.
  {
    StageTimer t(stage(UpdateStage::kPolicyLoss));
    st.policyLoss = policyLossAndGrad(batch.obs, noise_.policyEps.data(), noise_.policyTau.data(),
                                      noise_.policyW.data(), a, &st.q, &st.logProb);
  }
  // The policy's step, then 6: Polyak averaging of the targets; the policy's chain on one twin,
  // the target critics' averaging on the other (disjoint buffers).
  StageTimer t(stage(UpdateStage::kOptimizers));
  const T tau = static_cast<T>(config_.softTau);
  forTwins(twinPipelines_, [&](int twin) {
    if (twin == 0) {
      policyOpt_.step(policy_->params().value(), policy_->params().grad());
      if (config_.targetPolicy) targetPolicy_->params().softUpdateFrom(policy_->params(), tau);
      return;
    }
    for (int c = 0; c < 2; ++c)
      targetCritic_[c]->params().softUpdateFrom(critic_[c]->params(), tau);
  });
  ++updates_;
  return st;
}

template <class T>
void Learner<T>::setCriticTileRows(int rows) {
  for (int c = 0; c < 2; ++c) {
    critic_[c]->setTileRows(rows);
    targetCritic_[c]->setTileRows(rows);
  }
}

template <class T>
WeightSnapshot Learner<T>::snapshot() const {
  return makeSnapshot(policy_->params(), critic_[0]->params(), critic_[1]->params(),
                      static_cast<uint64_t>(updates_));
}

template class Learner<float>;
template class Learner<double>;

}  // namespace rl
}  // namespace e2dc
