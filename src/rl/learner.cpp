#include "e2dc/rl/learner.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include "e2dc/rl/fractions.h"
#include "e2dc/rl/quantile_critic.h"
#include "e2dc/rl/quantile_loss.h"
#include "e2dc/rl/scalar_critic.h"
#include "e2dc/util/binary_io.h"
#include "e2dc/util/threads.h"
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
      B_(config.batchSize),
      N_(isDistributional(config.variant) ? config.numQuantiles : 1),
      M_(config.targetQuantiles),
      K_(config.targetActions),
      obs_(config.obsDim),
      act_(config.actDim),
      rng_(config.seed) {
  const int BK = B_ * K_;
  policy_ = std::make_unique<GaussianPolicy<T>>(obs_, act_, config.hidden, std::max(B_, BK));
  targetPolicy_ = std::make_unique<GaussianPolicy<T>>(obs_, act_, config.hidden, BK);
  for (int c = 0; c < 2; ++c) {
    critic_[c] = makeCritic<T>(config, B_, B_ * N_);
    targetCritic_[c] = makeCritic<T>(config, BK, BK * M_);
  }
  // bfloat16: the large float products of every network take bf16 copies of their operands.
  for (auto* p : {&policy_->params(), &targetPolicy_->params(), &critic_[0]->params(),
                  &critic_[1]->params(), &targetCritic_[0]->params(), &targetCritic_[1]->params()})
    p->setPrecision(config.precision);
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

  const size_t B = B_, N = N_, M = M_, K = K_, A = act_, O = obs_;
  noise_.policyEps.resize(B * A);
  noise_.targetEps.resize(B * K * A);
  noise_.targetTau.resize(B * K * M);
  noise_.targetW.resize(B * K * M);
  noise_.predTau.resize(B * N);
  noise_.predW.resize(B * N);
  noise_.policyTau.resize(B * N);
  noise_.policyW.resize(B * N);
  newAct_.resize(B * A);
  logProb_.resize(B);
  nextObsRep_.resize(B * K * O);
  nextAct_.resize(B * K * A);
  nextLogProb_.resize(B * K);
  saNext_.resize(B * K * (O + A));
  zt1_.resize(B * K * M);
  zt2_.resize(B * K * M);
  atoms_.resize(B * K * M);
  atomW_.resize(B * K * M);
  sa_.resize(B * (O + A));
  for (int c = 0; c < 2; ++c) {
    saCritic_[c].resize(B * (O + A));
    pred_[c].resize(B * N);
    dPred_[c].resize(B * N);
  }
  q1_.resize(B * N);
  q2_.resize(B * N);
  dq1_.resize(B * N);
  dq2_.resize(B * N);
  dSa1_.resize(B * (O + A));
  dSa2_.resize(B * (O + A));
  dAct_.resize(B * A);
  dLogProb_.resize(B);
}

template <class T>
double Learner<T>::alpha() const {
  return std::exp(logAlpha_);
}

template <class T>
void Learner<T>::concatSa(const T* obs, const T* act, int rows, T* sa) const {
  const int D = obs_ + act_;
  for (int r = 0; r < rows; ++r) {
    std::copy(obs + static_cast<size_t>(r) * obs_, obs + static_cast<size_t>(r + 1) * obs_,
              sa + static_cast<size_t>(r) * D);
    std::copy(act + static_cast<size_t>(r) * act_, act + static_cast<size_t>(r + 1) * act_,
              sa + static_cast<size_t>(r) * D + obs_);
  }
}

template <class T>
void Learner<T>::drawNoise(Noise* n) {
  for (auto& e : n->policyEps) e = static_cast<T>(rng_.normal());
  for (auto& e : n->targetEps) e = static_cast<T>(rng_.normal());
  sampleFractions(config_.fractions, B_ * K_, M_, rng_, n->targetTau.data(), n->targetW.data());
  sampleFractions(config_.fractions, B_, N_, rng_, n->predTau.data(), n->predW.data());
  sampleFractions(config_.fractions, B_, N_, rng_, n->policyTau.data(), n->policyW.data());
}

template <class T>
template <class F>
void Learner<T>::forTwins(F&& f) {
#ifdef _OPENMP
  const bool sideBySide = twinPipelines_ && threads() == 2 && !omp_in_parallel();
#else
  const bool sideBySide = false;  // without OpenMP the region below would run once
#endif
  if (!sideBySide) {
    f(0);
    f(1);
    return;
  }
  // The timers are per thread: the second pipeline's products are timed on its own thread and
  // the stage's product time reported as the mean of the two pipelines'.
  TimeSplit& outer = timeSplit();
  const bool timed = outer.enabled;
  const int stage = outer.stage;
  const double before = outer.productSeconds[stage];
  double second = 0;
  long secondCalls = 0;
  std::exception_ptr error[2];
#pragma omp parallel num_threads(2)
  {
    // A team of one (a thread limit) runs both critics.
    const int t = omp_get_thread_num(), n = omp_get_num_threads();
    ScopedThreads one(1);
    TimeSplit& mine = timeSplit();
    const bool timeHere = timed && t == 1;
    if (timeHere) {
      mine.reset();
      mine.enabled = true;
      mine.stage = stage;
    }
    for (int c = t; c < 2; c += n) {
      try {
        f(c);
      } catch (...) {
        error[c] = std::current_exception();
      }
    }
    if (timeHere) {
      second = mine.productSeconds[stage];
      secondCalls = mine.productCalls[stage];
      mine.enabled = false;
    }
  }
  if (timed && secondCalls > 0) {
    outer.productSeconds[stage] = before + (outer.productSeconds[stage] - before + second) / 2;
    outer.productCalls[stage] += secondCalls;
  }
  for (auto& e : error)
    if (e) std::rethrow_exception(e);
}

template <class T>
void Learner<T>::computeTarget(const Batch<T>& batch, const Noise& noise, double alpha) {
  const int BK = B_ * K_;
  for (int b = 0; b < B_; ++b)
    for (int k = 0; k < K_; ++k)
      std::copy(batch.nextObs + static_cast<size_t>(b) * obs_,
                batch.nextObs + static_cast<size_t>(b + 1) * obs_,
                nextObsRep_.data() + (static_cast<size_t>(b) * K_ + k) * obs_);
  GaussianPolicy<T>& next = config_.targetPolicy ? *targetPolicy_ : *policy_;
  next.sample(nextObsRep_.data(), noise.targetEps.data(), BK, nextAct_.data(), nextLogProb_.data());
  concatSa(nextObsRep_.data(), nextAct_.data(), BK, saNext_.data());
  forTwins([&](int c) {
    targetCritic_[c]->evaluate(saNext_.data(), noise.targetTau.data(), BK, M_,
                               c == 0 ? zt1_.data() : zt2_.data());
  });
  const T g = static_cast<T>(config_.gamma), a = static_cast<T>(alpha);
  const T invK = T(1) / T(K_);
  for (int b = 0; b < B_; ++b) {
    const T discount = g * (T(1) - batch.terminal[b]);
    for (int k = 0; k < K_; ++k) {
      const size_t bk = static_cast<size_t>(b) * K_ + k;
      const T entropy = a * nextLogProb_[bk];
      for (int j = 0; j < M_; ++j) {
        const size_t i = bk * M_ + j;
        atoms_[i] = batch.reward[b] + discount * (std::min(zt1_[i], zt2_[i]) - entropy);
        atomW_[i] = noise.targetW[i] * invK;
      }
    }
  }
}

template <class T>
double Learner<T>::criticLossAndGrad(int c, const Batch<T>& batch, const T* tauHat, const T* atoms,
                                     const T* atomWeights, double* zStd) {
  Critic<T>& critic = *critic_[c];
  critic.params().zeroGrad();
  T* sa = saCritic_[c].data();
  T* pred = pred_[c].data();
  T* dPred = dPred_[c].data();
  concatSa(batch.obs, batch.action, B_, sa);
  critic.forward(sa, tauHat, B_, N_, pred);
  const int A = K_ * M_;
  double loss;
  if (critic.isQuantile()) {
    loss = quantileHuberLoss(pred, tauHat, B_, N_, atoms, atomWeights, A,
                             static_cast<T>(config_.huberKappa), dPred);
  } else {
    loss = weightedSquaredLoss(pred, B_, atoms, atomWeights, A, dPred);
  }
  if (zStd) {
    double s = 0;
    for (int b = 0; b < B_; ++b) {
      const T* z = pred + static_cast<size_t>(b) * N_;
      double m = 0, v = 0;
      for (int n = 0; n < N_; ++n) m += z[n];
      m /= N_;
      for (int n = 0; n < N_; ++n) v += (z[n] - m) * (z[n] - m);
      s += std::sqrt(v / N_);
    }
    *zStd = s / B_;
  }
  critic.backward(dPred, true, nullptr);
  return loss;
}

template <class T>
double Learner<T>::policyLossAndGrad(const T* obs, const T* eps, const T* tauHat, const T* weights,
                                     double alpha, double* qMean, double* logProbMean) {
  policy_->params().zeroGrad();
  policy_->sample(obs, eps, B_, newAct_.data(), logProb_.data());
  concatSa(obs, newAct_.data(), B_, sa_.data());
  forTwins([&](int c) {
    critic_[c]->forward(sa_.data(), tauHat, B_, N_, c == 0 ? q1_.data() : q2_.data());
  });
  const T a = static_cast<T>(alpha);
  const T invB = T(1) / T(B_);
  double loss = 0, qSum = 0, lpSum = 0;
  for (int b = 0; b < B_; ++b) {
    const size_t o = static_cast<size_t>(b) * N_;
    T Q1 = 0, Q2 = 0;
    for (int n = 0; n < N_; ++n) {
      Q1 += weights[o + n] * q1_[o + n];
      Q2 += weights[o + n] * q2_[o + n];
    }
    const bool first = Q1 <= Q2;
    const T Q = first ? Q1 : Q2;
    loss += static_cast<double>(a * logProb_[b] - Q);
    qSum += Q;
    lpSum += logProb_[b];
    for (int n = 0; n < N_; ++n) {
      dq1_[o + n] = first ? -invB * weights[o + n] : T(0);
      dq2_[o + n] = first ? T(0) : -invB * weights[o + n];
    }
    dLogProb_[b] = a * invB;
  }
  // dQ/da through both critics (no critic gradients), then into the policy.
  forTwins([&](int c) {
    critic_[c]->backward(c == 0 ? dq1_.data() : dq2_.data(), false,
                         c == 0 ? dSa1_.data() : dSa2_.data());
  });
  const int D = obs_ + act_;
  for (int b = 0; b < B_; ++b)
    for (int d = 0; d < act_; ++d) {
      const size_t i = static_cast<size_t>(b) * D + obs_ + d;
      dAct_[static_cast<size_t>(b) * act_ + d] = dSa1_[i] + dSa2_[i];
    }
  policy_->backward(dAct_.data(), dLogProb_.data(), B_);
  if (qMean) *qMean = qSum / B_;
  if (logProbMean) *logProbMean = lpSum / B_;
  return loss / B_;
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
  if (batch.size != B_)
    throw std::invalid_argument("Learner::update: batch of " + std::to_string(batch.size) +
                                ", configured " + std::to_string(B_));
  static_assert(static_cast<int>(UpdateStage::kCount) <= TimeSplit::kMaxStages, "stage slots");
  UpdateStats st;
  {
    StageTimer t(stage(UpdateStage::kNoise));
    drawNoise(&noise_);
  }
  // 1-2: policy sample on s, then the temperature step with log pi held constant.
  {
    StageTimer t(stage(UpdateStage::kPolicyStep));
    policy_->sample(batch.obs, noise_.policyEps.data(), B_, newAct_.data(), logProb_.data());
    if (config_.autoAlpha) {
      double g = 0;
      st.alphaLoss = alphaLossAndGrad(logProb_.data(), B_, &g);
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
    for (T v : atoms_) tm += v;
    st.targetMean = tm / atoms_.size();
  }
  // 4: both critics against the same atoms and fractions (neither loss depends on the other
  // critic's parameters), then each stepped.
  {
    StageTimer t(stage(UpdateStage::kCritics));
    forTwins([&](int c) {
      st.criticLoss[c] = criticLossAndGrad(c, batch, noise_.predTau.data(), atoms_.data(),
                                           atomW_.data(), c == 0 ? &st.zStd : nullptr);
    });
  }
  {
    StageTimer t(stage(UpdateStage::kOptimizers));
    for (int c = 0; c < 2; ++c)
      criticOpt_[c].step(critic_[c]->params().value(), critic_[c]->params().grad());
  }
  // 5: policy through the updated critics.
  {
    StageTimer t(stage(UpdateStage::kPolicyLoss));
    st.policyLoss = policyLossAndGrad(batch.obs, noise_.policyEps.data(), noise_.policyTau.data(),
                                      noise_.policyW.data(), a, &st.q, &st.logProb);
  }
  // The policy's step, then 6: Polyak averaging of the targets.
  StageTimer t(stage(UpdateStage::kOptimizers));
  policyOpt_.step(policy_->params().value(), policy_->params().grad());
  const T tau = static_cast<T>(config_.softTau);
  for (int c = 0; c < 2; ++c) targetCritic_[c]->params().softUpdateFrom(critic_[c]->params(), tau);
  if (config_.targetPolicy) targetPolicy_->params().softUpdateFrom(policy_->params(), tau);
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

// --- state ---

namespace {
constexpr uint32_t kLearnerStateTag = 0x4c524e31;  // "LRN1"

template <class T>
void putParams(ByteWriter& w, const nn::ParamSet<T>& p) {
  w.putArray(p.value(), p.size());
}
template <class T>
void putAdam(ByteWriter& w, const nn::Adam<T>& a) {
  w.put<int64_t>(a.steps());
  w.putVector(a.m());
  w.putVector(a.v());
}
}  // namespace

template <class T>
void Learner<T>::save(ByteWriter& w) const {
  w.put<uint32_t>(kLearnerStateTag);
  w.put<uint32_t>(sizeof(T));
  w.put<int32_t>(static_cast<int32_t>(config_.variant));
  for (int v : {obs_, act_, config_.hidden, config_.embedDim, B_, N_, M_, K_}) w.put<int32_t>(v);
  w.put<double>(config_.gamma);  // what the critic's returns are discounted by
  w.put<int64_t>(updates_);
  w.put<double>(logAlpha_);
  putParams(w, policy_->params());
  putParams(w, targetPolicy_->params());
  for (int c = 0; c < 2; ++c) putParams(w, critic_[c]->params());
  for (int c = 0; c < 2; ++c) putParams(w, targetCritic_[c]->params());
  putAdam(w, policyOpt_);
  for (int c = 0; c < 2; ++c) putAdam(w, criticOpt_[c]);
  putAdam(w, alphaOpt_);
  for (uint64_t s : rng_.state()) w.put<uint64_t>(s);
}

template <class T>
bool Learner<T>::load(ByteReader& r, std::string* error, bool validateOnly) {
  auto fail = [&](const std::string& s) {
    if (error) *error = s;
    return false;
  };
  uint32_t tag = 0, scalar = 0;
  int32_t variant = 0;
  if (!r.get(&tag) || tag != kLearnerStateTag) return fail("learner section missing or corrupt");
  if (!r.get(&scalar) || scalar != sizeof(T))
    return fail("learner state was saved with " + std::to_string(scalar) + "-byte scalars");
  if (!r.get(&variant) || variant != static_cast<int32_t>(config_.variant))
    return fail("learner state is of variant " + variantName(static_cast<Variant>(variant)) +
                ", this learner is " + variantName(config_.variant));
  const char* names[] = {"obs_dim",    "act_dim",       "hidden",           "embed_dim",
                         "batch_size", "num_quantiles", "target_quantiles", "target_actions"};
  const int mine[] = {obs_, act_, config_.hidden, config_.embedDim, B_, N_, M_, K_};
  for (int i = 0; i < 8; ++i) {
    int32_t v = 0;
    if (!r.get(&v)) return fail("learner section is truncated");
    if (v != mine[i]) {
      return fail(std::string("checkpoint has ") + names[i] + " = " + std::to_string(v) +
                  ", this learner " + std::to_string(mine[i]));
    }
  }
  double gamma = 0;
  if (!r.get(&gamma)) return fail("learner section is truncated");
  if (gamma != config_.gamma) {
    std::ostringstream s;
    s << "checkpoint has gamma = " << gamma << ", this learner " << config_.gamma;
    return fail(s.str());
  }
  // Read everything into temporaries first: a failure leaves the learner untouched.
  int64_t updates = 0;
  double logAlpha = 0;
  if (!r.get(&updates) || !r.get(&logAlpha)) return fail("learner section is truncated");
  std::vector<AlignedVector<T>> params;
  std::vector<nn::ParamSet<T>*> sets = {&policy_->params(),          &targetPolicy_->params(),
                                        &critic_[0]->params(),       &critic_[1]->params(),
                                        &targetCritic_[0]->params(), &targetCritic_[1]->params()};
  for (auto* s : sets) {
    params.emplace_back(s->size());
    if (!r.getArray(params.back().data(), s->size()))
      return fail("network parameters are truncated or of the wrong size");
  }
  struct AdamState {
    int64_t t = 0;
    AlignedVector<T> m, v;
  };
  std::vector<AdamState> adam(3);
  nn::Adam<T>* opts[3] = {&policyOpt_, &criticOpt_[0], &criticOpt_[1]};
  for (int i = 0; i < 3; ++i) {
    if (!r.get(&adam[i].t) || !r.getVector(&adam[i].m, opts[i]->size()) ||
        !r.getVector(&adam[i].v, opts[i]->size()) || adam[i].m.size() != opts[i]->size() ||
        adam[i].v.size() != opts[i]->size())
      return fail("optimizer state is truncated or of the wrong size");
  }
  int64_t alphaT = 0;
  std::vector<double> alphaM, alphaV;
  if (!r.get(&alphaT) || !r.getVector(&alphaM, 1) || !r.getVector(&alphaV, 1) ||
      alphaM.size() != 1 || alphaV.size() != 1)
    return fail("temperature optimizer state is truncated");
  std::array<uint64_t, Rng::kStateWords> rs;
  for (auto& s : rs)
    if (!r.get(&s)) return fail("generator state is truncated");
  for (const auto& p : params)
    for (T v : p)
      if (!std::isfinite(v)) return fail("network parameters contain NaN/Inf");
  if (!std::isfinite(logAlpha)) return fail("log_alpha is not finite");
  if (validateOnly) return true;

  for (size_t i = 0; i < sets.size(); ++i)
    std::copy(params[i].begin(), params[i].end(), sets[i]->value());
  for (int i = 0; i < 3; ++i) {
    opts[i]->setSteps(adam[i].t);
    opts[i]->m() = adam[i].m;
    opts[i]->v() = adam[i].v;
  }
  alphaOpt_.setSteps(alphaT);
  alphaOpt_.m().assign(alphaM.begin(), alphaM.end());
  alphaOpt_.v().assign(alphaV.begin(), alphaV.end());
  updates_ = updates;
  logAlpha_ = logAlpha;
  rng_.setState(rs);
  return true;
}

template class Learner<float>;
template class Learner<double>;

}  // namespace rl
}  // namespace e2dc
