#include "e2dc/rl/actor.h"

#include <algorithm>
#include <stdexcept>

#include "e2dc/rl/quantile_critic.h"
#include "e2dc/rl/scalar_critic.h"
#include "e2dc/rl/ucb_selector.h"

namespace e2dc {
namespace rl {

Actor::Actor(const LearnerConfig& learner, const ActorConfig& actor)
    : learnerConfig_(learner),
      actorConfig_(actor),
      obs_(learner.obsDim),
      act_(learner.actDim),
      L_(actor.ucb ? actor.candidates : 1),
      N_(isDistributional(learner.variant) ? actor.numQuantiles : 1) {
  std::string error;
  if (!validate(learner, &error) || !validate(actor, &error))
    throw std::invalid_argument("actor configuration: " + error);
  if (actor.ucb && !isDistributional(learner.variant))
    throw std::invalid_argument("actor configuration: UCB needs a quantile critic, variant " +
                                variantName(learner.variant) + " has none");
  policy_ = std::make_unique<GaussianPolicy<float>>(obs_, act_, learner.hidden, L_);
  for (int c = 0; c < 2; ++c) {
    if (isDistributional(learner.variant)) {
      auto q = std::make_unique<QuantileCritic<float>>(obs_, act_, learner.hidden, learner.embedDim,
                                                       L_, L_ * N_);
      critic_[c] = std::move(q);
    } else {
      critic_[c] = std::make_unique<ScalarCritic<float>>(obs_, act_, learner.hidden, L_);
    }
  }
  // Same initial weights as a learner with this seed, so version 0 means the same on both sides.
  Rng rng(learner.seed);
  policy_->init(rng);
  for (int c = 0; c < 2; ++c) critic_[c]->init(rng);

  layout_ = makeSnapshot(policy_->params(), critic_[0]->params(), critic_[1]->params(), 0).layout;

  decision_.candidates = L_;
  decision_.quantiles = isDistributional(learner.variant) ? N_ : 0;
  decision_.actDim = act_;
  decision_.actions.resize(static_cast<size_t>(L_) * act_);
  decision_.mean.resize(L_);
  decision_.stdDev.resize(L_);
  decision_.score.resize(L_);
  decision_.values.resize(static_cast<size_t>(L_) * N_);
  fixedFractions_.resize(N_);
  for (int n = 0; n < N_; ++n) fixedFractions_[n] = (n + 0.5f) / N_;
  decision_.fractions = fixedFractions_;
  obsRep_.resize(static_cast<size_t>(L_) * obs_);
  eps_.resize(static_cast<size_t>(L_) * act_);
  logProb_.resize(L_);
  sa_.resize(static_cast<size_t>(L_) * (obs_ + act_));
  z1_.resize(static_cast<size_t>(L_) * N_);
  z2_.resize(static_cast<size_t>(L_) * N_);
  for (int c = 0; c < 2; ++c) {
    emb_[c].resize(static_cast<size_t>(N_) * learner.hidden);
    if (actor.fractions == UcbFractions::kSampled)
      drawnEmb_[c].resize(static_cast<size_t>(N_) * learner.hidden);
  }
  embedFixedFractions();
}

QuantileCritic<float>* Actor::quantileCritic(int c) {
  return isDistributional(learnerConfig_.variant)
             ? static_cast<QuantileCritic<float>*>(critic_[c].get())
             : nullptr;
}

void Actor::embedFixedFractions() {
  for (int c = 0; c < 2; ++c)
    if (QuantileCritic<float>* q = quantileCritic(c))
      q->embedFractions(fixedFractions_.data(), N_, emb_[c].data());
}

Actor::~Actor() = default;

bool Actor::loadWeights(const WeightSnapshot& snap, std::string* error) {
  if (!checkSnapshot(snap, layout(), error)) return false;
  if (snap.version <= version_) {
    if (error) {
      *error = "weights version " + std::to_string(snap.version) + " is not newer than " +
               std::to_string(version_);
    }
    return false;
  }
  const float* p = snap.data.data();
  nn::ParamSet<float>* sets[3] = {&policy_->params(), &critic_[0]->params(), &critic_[1]->params()};
  for (auto* s : sets) {
    std::copy(p, p + s->size(), s->value());
    p += s->size();
  }
  version_ = snap.version;
  embedFixedFractions();
  return true;
}

void Actor::syncFrom(const Learner<float>& learner) {
  const nn::ParamSet<float>* src[3] = {&learner.policy().params(), &learner.critic(0).params(),
                                       &learner.critic(1).params()};
  nn::ParamSet<float>* dst[3] = {&policy_->params(), &critic_[0]->params(), &critic_[1]->params()};
  for (int i = 0; i < 3; ++i) {
    if (!dst[i]->sameLayout(*src[i]))
      throw std::invalid_argument("Actor::syncFrom: the learner's networks have another layout");
    std::copy(src[i]->value(), src[i]->value() + src[i]->size(), dst[i]->value());
  }
  version_ = static_cast<uint64_t>(learner.updates());
  embedFixedFractions();
}

void Actor::summarize(int L, const AlignedVector<float>* embedding) {
  for (int l = 0; l < L; ++l)
    std::copy(decision_.actions.data() + static_cast<size_t>(l) * act_,
              decision_.actions.data() + static_cast<size_t>(l + 1) * act_,
              sa_.data() + static_cast<size_t>(l) * (obs_ + act_) + obs_);
  if (isDistributional(learnerConfig_.variant)) {
    for (int c = 0; c < 2; ++c)
      quantileCritic(c)->forwardWithEmbedding(sa_.data(), embedding[c].data(), L, N_,
                                              c == 0 ? z1_.data() : z2_.data());
  } else {
    critic_[0]->forward(sa_.data(), nullptr, L, 1, z1_.data());
    critic_[1]->forward(sa_.data(), nullptr, L, 1, z2_.data());
  }
  const size_t n = static_cast<size_t>(L) * N_;
  for (size_t i = 0; i < n; ++i) decision_.values[i] = std::min(z1_[i], z2_[i]);
  // An IQN critic need not be monotone in tau; sorting each candidate's values is the monotone
  // rearrangement into a proper quantile function and leaves mean and std unchanged.
  for (int l = 0; l < L; ++l)
    std::sort(decision_.values.begin() + static_cast<size_t>(l) * N_,
              decision_.values.begin() + static_cast<size_t>(l + 1) * N_);
  const double lambda = actorConfig_.ucb ? actorConfig_.lambda : 0.0;
  decision_.candidates = L;
  decision_.chosen = selectUcb(decision_.values.data(), L, N_, lambda, decision_.mean.data(),
                               decision_.stdDev.data(), decision_.score.data());
}

const Decision& Actor::act(const float* obs, Rng& rng) {
  for (int l = 0; l < L_; ++l) {
    std::copy(obs, obs + obs_, obsRep_.data() + static_cast<size_t>(l) * obs_);
    std::copy(obs, obs + obs_, sa_.data() + static_cast<size_t>(l) * (obs_ + act_));
  }
  for (auto& e : eps_) e = static_cast<float>(rng.normal());
  policy_->sample(obsRep_.data(), eps_.data(), L_, decision_.actions.data(), logProb_.data());
  if (actorConfig_.fractions == UcbFractions::kSampled && quantileCritic(0)) {
    // Fresh fractions tau ~ U(0, 1) for this decision; sorted, so that the sorted values line up
    // with them as a quantile function. Mean and std are the plain sample ones.
    for (float& t : decision_.fractions) t = static_cast<float>(rng.uniform(0.0, 1.0));
    std::sort(decision_.fractions.begin(), decision_.fractions.end());
    for (int c = 0; c < 2; ++c)
      quantileCritic(c)->embedFractions(decision_.fractions.data(), N_, drawnEmb_[c].data());
    summarize(L_, drawnEmb_);
  } else {
    summarize(L_, emb_);
  }
  return decision_;
}

const Decision& Actor::actDeterministic(const float* obs) {
  std::copy(obs, obs + obs_, sa_.data());
  policy_->deterministic(obs, 1, decision_.actions.data());
  if (actorConfig_.fractions == UcbFractions::kSampled)
    std::copy(fixedFractions_.begin(), fixedFractions_.end(), decision_.fractions.begin());
  summarize(1, emb_);
  return decision_;
}

}  // namespace rl
}  // namespace e2dc
