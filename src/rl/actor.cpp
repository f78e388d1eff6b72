#include "e2dc/rl/actor.h"

#include <algorithm>
#include <stdexcept>

#include "e2dc/rl/candidate_selector.h"
#include "e2dc/rl/quantile_critic.h"
#include "e2dc/rl/scalar_critic.h"

namespace e2dc {
namespace rl {

Actor::Actor(const LearnerConfig& learner, const ActorConfig& actor)
    : learnerConfig_(learner),
      actorConfig_(actor),
      obs_(learner.obsDim),
      act_(learner.actDim),
      L_(actor.candidates),
      N_(isDistributional(learner.variant) ? actor.numQuantiles : 1) {
  std::string error;
  if (!validate(learner, actor, &error))
    throw std::invalid_argument("actor configuration: " + error);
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
    const size_t width = static_cast<size_t>(critic_[c]->embeddingWidth());
    emb_[c].resize(static_cast<size_t>(N_) * width);
    if (actor.fractions == Fractions::kSampled) drawnEmb_[c].resize(N_ * width);
  }
  embedFixedFractions();
}

const char* ruleName(Rule r) {
  switch (r) {
    case Rule::kUcb:
      return "ucb";
    case Rule::kMean:
      return "mean";
    case Rule::kCvar:
      return "cvar";
    case Rule::kSample:
      return "sample";
    case Rule::kDeterministic:
      return "deterministic";
  }
  return "?";
}

Rule ruleOf(Selection s) {
  switch (s) {
    case Selection::kSample:
      return Rule::kSample;
    case Selection::kUcb:
      return Rule::kUcb;
    case Selection::kMean:
      return Rule::kMean;
    case Selection::kCvar:
      return Rule::kCvar;
  }
  return Rule::kSample;
}

void Actor::embedFixedFractions() {
  for (int c = 0; c < 2; ++c)
    critic_[c]->embedFractions(fixedFractions_.data(), N_, emb_[c].data());
}

bool Actor::setSelection(Selection selection, double lambda, double riskLevel, std::string* error) {
  ActorConfig next = actorConfig_;
  next.selection = selection;
  next.lambda = lambda;
  next.riskLevel = riskLevel;
  if (!validate(learnerConfig_, next, error)) return false;
  actorConfig_ = next;
  return true;
}

Actor::~Actor() = default;

bool Actor::loadWeights(const WeightSnapshot& snap, std::string* error, bool requireNewer) {
  if (!checkSnapshot(snap, layout(), error)) return false;
  if (requireNewer && snap.version <= version_) {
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

void Actor::summarize(int L, Rule rule, const AlignedVector<float>* embedding) {
  for (int l = 0; l < L; ++l)
    std::copy(decision_.actions.data() + static_cast<size_t>(l) * act_,
              decision_.actions.data() + static_cast<size_t>(l + 1) * act_,
              sa_.data() + static_cast<size_t>(l) * (obs_ + act_) + obs_);
  const int nFrac = critic_[0]->isQuantile() ? N_ : 1;
  for (int c = 0; c < 2; ++c)
    critic_[c]->forwardWithEmbedding(sa_.data(), embedding[c].data(), L, nFrac,
                                     c == 0 ? z1_.data() : z2_.data());
  const size_t n = static_cast<size_t>(L) * N_;
  for (size_t i = 0; i < n; ++i) decision_.values[i] = std::min(z1_[i], z2_[i]);
  // An IQN critic need not be monotone in tau; sorting each candidate's values is the monotone
  // rearrangement into a proper quantile function and leaves mean and std unchanged.
  for (int l = 0; l < L; ++l)
    std::sort(decision_.values.begin() + static_cast<size_t>(l) * N_,
              decision_.values.begin() + static_cast<size_t>(l + 1) * N_);
  // One sample and the deterministic action are scored by their mean (nothing to choose).
  const Selection scoring = rule == Rule::kMean   ? Selection::kMean
                            : rule == Rule::kCvar ? Selection::kCvar
                            : rule == Rule::kUcb  ? Selection::kUcb
                                                  : Selection::kSample;
  decision_.rule = rule;
  decision_.lambda = rule == Rule::kUcb ? actorConfig_.lambda : 0.0;
  decision_.riskLevel = rule == Rule::kCvar ? actorConfig_.riskLevel : 0.0;
  decision_.candidates = L;
  decision_.chosen = selectCandidate(scoring, decision_.values.data(), L, N_, decision_.lambda,
                                     actorConfig_.riskLevel, decision_.mean.data(),
                                     decision_.stdDev.data(), decision_.score.data());
}

const Decision& Actor::decide(const float* obs, Rng& rng, Rule rule, bool drawFractions) {
  const int L = rule == Rule::kSample ? 1 : L_;
  for (int l = 0; l < L; ++l) {
    std::copy(obs, obs + obs_, obsRep_.data() + static_cast<size_t>(l) * obs_);
    std::copy(obs, obs + obs_, sa_.data() + static_cast<size_t>(l) * (obs_ + act_));
  }
  for (int i = 0; i < L * act_; ++i) eps_[i] = static_cast<float>(rng.normal());
  policy_->sample(obsRep_.data(), eps_.data(), L, decision_.actions.data(), logProb_.data());
  if (drawFractions && critic_[0]->isQuantile()) {
    // Fresh fractions tau ~ U(0, 1) for this decision; sorted, so that the sorted values line up
    // with them as a quantile function. Mean and std are the plain sample ones.
    for (float& t : decision_.fractions) t = static_cast<float>(rng.uniform(0.0, 1.0));
    std::sort(decision_.fractions.begin(), decision_.fractions.end());
    for (int c = 0; c < 2; ++c)
      critic_[c]->embedFractions(decision_.fractions.data(), N_, drawnEmb_[c].data());
    summarize(L, rule, drawnEmb_);
  } else {
    std::copy(fixedFractions_.begin(), fixedFractions_.end(), decision_.fractions.begin());
    summarize(L, rule, emb_);
  }
  return decision_;
}

const Decision& Actor::act(const float* obs, Rng& rng) {
  return decide(obs, rng, ruleOf(actorConfig_.selection),
                actorConfig_.fractions == Fractions::kSampled);
}

const Decision& Actor::actCandidates(const float* obs, Rng& rng) {
  return decide(obs, rng, ruleOf(actorConfig_.selection), false);
}

const Decision& Actor::actDeterministic(const float* obs) {
  std::copy(obs, obs + obs_, sa_.data());
  policy_->deterministic(obs, 1, decision_.actions.data());
  std::copy(fixedFractions_.begin(), fixedFractions_.end(), decision_.fractions.begin());
  summarize(1, Rule::kDeterministic, emb_);
  return decision_;
}

}  // namespace rl
}  // namespace e2dc
