// Tests of the acting side (rl/actor.h): how each selection acts (one sample, or the best of L
// candidates by ucb, mean or cvar, at fixed or sampled fractions), the deterministic action,
// evaluation by candidates, changing the selection between decisions, the decision's structure
// and determinism, and which weight snapshots the actor takes.
#include "e2dc/rl/actor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "e2dc/rl/candidate_selector.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/quantile_critic.h"

namespace e2dc {
namespace rl {
namespace {

struct Configs {
  LearnerConfig learner;
  ActorConfig actor;
};

Configs smallConfigs(Selection selection = Selection::kUcb) {
  Configs c;
  c.learner.obsDim = 3;
  c.learner.actDim = 2;
  c.learner.hidden = 16;
  c.learner.embedDim = 8;
  c.learner.batchSize = 4;
  c.learner.numQuantiles = 8;
  c.learner.seed = 5;
  applyVariant(Variant::kE2dc, &c.learner, &c.actor);
  c.actor.candidates = 5;
  c.actor.numQuantiles = 7;
  c.actor.lambda = 2.0;
  c.actor.selection = selection;
  return c;
}

const float kObs[3] = {0.3f, -0.7f, 1.1f};

const nn::TensorInfo* findTensor(const WeightSnapshot& s, const std::string& name) {
  for (const auto& t : s.layout)
    if (t.name == name) return &t;
  ADD_FAILURE() << "no tensor " << name;
  return nullptr;
}

// y = W x + b for the named linear layer of a snapshot, in double.
std::vector<double> linear(const WeightSnapshot& s, const std::string& name,
                           const std::vector<double>& x) {
  const nn::TensorInfo* w = findTensor(s, name + ".weight");
  const nn::TensorInfo* b = findTensor(s, name + ".bias");
  if (!w || !b) return {};
  EXPECT_EQ(static_cast<size_t>(w->cols), x.size());
  std::vector<double> y(w->rows);
  for (int o = 0; o < w->rows; ++o) {
    double acc = s.data[b->offset + o];
    for (int i = 0; i < w->cols; ++i) acc += s.data[w->offset + o * w->cols + i] * x[i];
    y[o] = acc;
  }
  return y;
}

// The policy's mean and clamped log-std at obs, recomputed from the snapshot's numbers.
void policyHeads(const WeightSnapshot& s, const float* obs, std::vector<double>* mu,
                 std::vector<double>* logStd) {
  std::vector<double> h(obs, obs + 3);
  h = linear(s, "policy/l1", h);
  for (double& v : h) v = std::max(v, 0.0);
  h = linear(s, "policy/l2", h);
  for (double& v : h) v = std::max(v, 0.0);
  *mu = linear(s, "policy/mean", h);
  *logStd = linear(s, "policy/log_std", h);
  for (double& v : *logStd) v = std::min(std::max(v, -20.0), 2.0);
}

// Structural checks every exploring decision must pass.
void checkDecision(const Decision& d, int L, int N, double lambda, bool midpoints = true) {
  ASSERT_EQ(d.candidates, L);
  ASSERT_EQ(d.quantiles, N);
  ASSERT_EQ(d.actDim, 2);
  ASSERT_GE(d.actions.size(), static_cast<size_t>(L) * 2);
  ASSERT_GE(d.values.size(), static_cast<size_t>(L) * N);
  ASSERT_EQ(d.fractions.size(), static_cast<size_t>(N));
  for (int n = 0; midpoints && n < N; ++n) EXPECT_FLOAT_EQ(d.fractions[n], (n + 0.5f) / N) << n;
  for (int i = 0; i < L * 2; ++i) {
    EXPECT_GE(d.actions[i], -1.f);
    EXPECT_LE(d.actions[i], 1.f);
  }
  int best = 0;
  for (int l = 0; l < L; ++l) {
    const float* v = d.values.data() + l * N;
    double m = 0;
    for (int n = 0; n < N; ++n) {
      EXPECT_TRUE(std::isfinite(v[n]));
      if (n > 0) {
        EXPECT_LE(v[n - 1], v[n]) << "candidate " << l << " values not sorted";
      }
      m += v[n];
    }
    m /= N;
    double var = 0;
    for (int n = 0; n < N; ++n) var += (v[n] - m) * (v[n] - m);
    const double sd = std::sqrt(var / N);  // population std
    EXPECT_NEAR(d.mean[l], m, 1e-5 * (1 + std::abs(m)));
    EXPECT_NEAR(d.stdDev[l], sd, 1e-5 * (1 + sd));
    EXPECT_NEAR(d.score[l], d.mean[l] + lambda * d.stdDev[l], 1e-5 * (1 + std::abs(d.score[l])));
    if (d.score[l] > d.score[best]) best = l;
  }
  EXPECT_EQ(d.chosen, best);
  EXPECT_EQ(d.action(), d.actions.data() + d.chosen * 2);
}

// A deep copy of the fields of a decision that a decision depends on.
struct DecisionCopy {
  int candidates, chosen;
  std::vector<float> actions, mean, stdDev, score, values;
  explicit DecisionCopy(const Decision& d)
      : candidates(d.candidates),
        chosen(d.chosen),
        actions(d.actions.begin(), d.actions.begin() + d.candidates * d.actDim),
        mean(d.mean.begin(), d.mean.begin() + d.candidates),
        stdDev(d.stdDev.begin(), d.stdDev.begin() + d.candidates),
        score(d.score.begin(), d.score.begin() + d.candidates),
        values(d.values.begin(), d.values.begin() + d.candidates * std::max(d.quantiles, 1)) {}
  bool operator==(const DecisionCopy& o) const {
    return candidates == o.candidates && chosen == o.chosen && actions == o.actions &&
           mean == o.mean && stdDev == o.stdDev && score == o.score && values == o.values;
  }
};

DecisionCopy decide(Actor& actor, uint64_t seed) {
  Rng rng(seed);
  return DecisionCopy(actor.act(kObs, rng));
}

// A batch of 4 transitions built by hand.
struct HandBatch {
  float obs[12] = {0.1f, 0.2f, 0.3f, -0.5f, 0.0f, 0.9f, 1.0f, -1.0f, 0.5f, 0.2f, 0.2f, -0.2f};
  float action[8] = {0.5f, -0.5f, 0.9f, 0.1f, -0.3f, -0.8f, 0.0f, 0.7f};
  float reward[4] = {1.0f, -0.5f, 0.25f, 2.0f};
  float nextObs[12] = {0.2f, 0.1f, 0.3f, -0.4f, 0.1f, 0.8f, 0.9f, -0.9f, 0.6f, 0.3f, 0.1f, -0.1f};
  float terminal[4] = {0.f, 0.f, 1.f, 0.f};
  Batch<float> batch() const {
    Batch<float> b;
    b.size = 4;
    b.obs = obs;
    b.action = action;
    b.reward = reward;
    b.nextObs = nextObs;
    b.terminal = terminal;
    return b;
  }
};

TEST(Actor, UcbDecisionStructure) {
  Configs c = smallConfigs();
  Actor actor(c.learner, c.actor);
  EXPECT_EQ(actor.version(), 0u);
  for (uint64_t seed : {1, 2, 3}) {
    Rng rng(seed);
    const Decision& d = actor.act(kObs, rng);
    checkDecision(d, 5, 7, 2.0);
  }
}

// The candidates are tanh(mu + sigma * eps), eps the generator's normals in order, with mu and
// sigma recomputed here from the weights (the actor starts from the learner's initial weights).
TEST(Actor, CandidatesAreTanhGaussianSamples) {
  Configs c = smallConfigs();
  Learner<float> learner(c.learner);
  const WeightSnapshot s = learner.snapshot();
  Actor actor(c.learner, c.actor);
  std::vector<double> mu, ls;
  policyHeads(s, kObs, &mu, &ls);
  ASSERT_EQ(mu.size(), 2u);
  Rng rng(77), replay(77);
  const Decision& d = actor.act(kObs, rng);
  for (int l = 0; l < 5; ++l) {
    for (int k = 0; k < 2; ++k) {
      const double eps = static_cast<float>(replay.normal());
      EXPECT_NEAR(d.actions[l * 2 + k], std::tanh(mu[k] + std::exp(ls[k]) * eps), 1e-5)
          << "candidate " << l << " dim " << k;
    }
  }
  // Different noise, different candidates.
  Rng other(78);
  const DecisionCopy a = decide(actor, 77);
  EXPECT_FALSE(a == DecisionCopy(actor.act(kObs, other)));
}

TEST(Actor, SameSeedSameDecision) {
  Configs c = smallConfigs();
  Actor a(c.learner, c.actor), b(c.learner, c.actor);
  const DecisionCopy first = decide(a, 9);
  decide(a, 10);
  EXPECT_TRUE(first == decide(a, 9));
  EXPECT_TRUE(first == decide(b, 9));  // another actor with the same configuration
}

TEST(Actor, SelectionSampleIsOneCandidate) {
  Configs c = smallConfigs(Selection::kSample);
  Actor actor(c.learner, c.actor);
  Rng rng(4);
  const Decision& d = actor.act(kObs, rng);
  // One sample's score is the mean (lambda is not used).
  checkDecision(d, 1, 7, 0.0);
  EXPECT_EQ(d.chosen, 0);
  EXPECT_FLOAT_EQ(d.score[0], d.mean[0]);
}

TEST(Actor, DeterministicIsTanhMuAndIgnoresRng) {
  Configs c = smallConfigs();
  Learner<float> learner(c.learner);
  Actor actor(c.learner, c.actor);
  std::vector<double> mu, ls;
  policyHeads(learner.snapshot(), kObs, &mu, &ls);
  const DecisionCopy det(actor.actDeterministic(kObs));
  EXPECT_EQ(det.candidates, 1);
  EXPECT_EQ(det.chosen, 0);
  EXPECT_NEAR(det.actions[0], std::tanh(mu[0]), 1e-6);
  EXPECT_NEAR(det.actions[1], std::tanh(mu[1]), 1e-6);
  // Exploring decisions with any generator in between change nothing.
  for (uint64_t seed : {1, 100, 1000}) {
    decide(actor, seed);
    EXPECT_TRUE(det == DecisionCopy(actor.actDeterministic(kObs)));
  }
  // And an exploring decision after it has L candidates again.
  Rng rng(3);
  EXPECT_EQ(actor.act(kObs, rng).candidates, 5);
}

// ucb_fractions: sampled draws N fractions per decision (sorted, in [0, 1)); the candidates'
// values are min(Z1, Z2) at exactly those fractions (recomputed here with critics holding the
// same weights), scored by the plain mean and population std. Evaluation keeps the midpoints.
TEST(Actor, SampledFractionsAreDrawnPerDecisionAndScoreTheCandidates) {
  Configs c = smallConfigs();
  c.actor.fractions = Fractions::kSampled;
  const int N = c.actor.numQuantiles, L = c.actor.candidates;
  Learner<float> learner(c.learner);
  Actor actor(c.learner, c.actor);
  QuantileCritic<float> z[2] = {{3, 2, c.learner.hidden, c.learner.embedDim, 1, N},
                                {3, 2, c.learner.hidden, c.learner.embedDim, 1, N}};
  for (int k = 0; k < 2; ++k) {
    const auto& src = learner.critic(k).params();
    std::copy(src.value(), src.value() + src.size(), z[k].params().value());
  }
  std::vector<float> previous;
  for (uint64_t seed : {1, 2, 3}) {
    Rng rng(seed);
    const Decision& d = actor.act(kObs, rng);
    checkDecision(d, L, N, c.actor.lambda, /*midpoints=*/false);
    for (int n = 0; n < N; ++n) {
      EXPECT_GE(d.fractions[n], 0.f);
      EXPECT_LT(d.fractions[n], 1.f);
      if (n > 0) {
        EXPECT_LE(d.fractions[n - 1], d.fractions[n]);
      }
    }
    EXPECT_NE(std::vector<float>(d.fractions), previous) << "fractions not redrawn";
    previous = d.fractions;
    for (int l = 0; l < L; ++l) {
      float sa[5] = {kObs[0], kObs[1], kObs[2], d.actions[2 * l], d.actions[2 * l + 1]};
      std::vector<float> z1(N), z2(N), want(N);
      z[0].forward(sa, d.fractions.data(), 1, N, z1.data());
      z[1].forward(sa, d.fractions.data(), 1, N, z2.data());
      for (int n = 0; n < N; ++n) want[n] = std::min(z1[n], z2[n]);
      std::sort(want.begin(), want.end());
      for (int n = 0; n < N; ++n)
        EXPECT_NEAR(d.values[l * N + n], want[n], 1e-5 * (1 + std::abs(want[n])));
    }
  }
  const Decision& det = actor.actDeterministic(kObs);
  for (int n = 0; n < N; ++n) EXPECT_FLOAT_EQ(det.fractions[n], (n + 0.5f) / N);
}

// Fixed fractions are the default, and the same seed gives the same candidates either way (the
// fractions are drawn after the policy noise).
TEST(Actor, FixedFractionsByDefaultAndTheSameCandidatesWhenSampled) {
  Configs c = smallConfigs();
  EXPECT_EQ(c.actor.fractions, Fractions::kFixed);
  Actor fixed(c.learner, c.actor);
  c.actor.fractions = Fractions::kSampled;
  Actor sampled(c.learner, c.actor);
  EXPECT_EQ(decide(fixed, 8).actions, decide(sampled, 8).actions);
}

class ActorWeights : public ::testing::Test {
 protected:
  ActorWeights() : configs_(smallConfigs()), learner_(configs_.learner) {
    HandBatch hb;
    learner_.update(hb.batch());
  }
  // Checks that a snapshot is refused with a message containing `word`, and that the actor's
  // decisions and version are unchanged.
  void expectRefused(Actor& actor, const WeightSnapshot& snap, const std::string& word) {
    const DecisionCopy before = decide(actor, 21);
    const DecisionCopy detBefore(actor.actDeterministic(kObs));
    const uint64_t version = actor.version();
    std::string error;
    EXPECT_FALSE(actor.loadWeights(snap, &error));
    EXPECT_NE(error.find(word), std::string::npos)
        << "error '" << error << "' lacks '" << word << "'";
    EXPECT_EQ(actor.version(), version);
    EXPECT_TRUE(before == decide(actor, 21));
    EXPECT_TRUE(detBefore == DecisionCopy(actor.actDeterministic(kObs)));
    // A null error pointer is fine too.
    EXPECT_FALSE(actor.loadWeights(snap, nullptr));
  }
  Configs configs_;
  Learner<float> learner_;
};

TEST_F(ActorWeights, LayoutMatchesLearnerSnapshot) {
  Actor actor(configs_.learner, configs_.actor);
  const WeightSnapshot s = learner_.snapshot();
  EXPECT_EQ(s.version, 1u);
  ASSERT_EQ(actor.layout().size(), s.layout.size());
  for (size_t i = 0; i < s.layout.size(); ++i) EXPECT_TRUE(actor.layout()[i] == s.layout[i]) << i;
}

TEST_F(ActorWeights, RefusesWrongName) {
  Actor actor(configs_.learner, configs_.actor);
  WeightSnapshot s = learner_.snapshot();
  s.layout[2].name = "policy/bogus.weight";
  expectRefused(actor, s, "bogus");
}

TEST_F(ActorWeights, RefusesWrongShape) {
  Actor actor(configs_.learner, configs_.actor);
  WeightSnapshot s = learner_.snapshot();
  // Same size, other shape: 16x3 -> 3x16.
  ASSERT_EQ(s.layout[0].name, "policy/l1.weight");
  std::swap(s.layout[0].rows, s.layout[0].cols);
  expectRefused(actor, s, "policy/l1.weight");
  expectRefused(actor, s, "3x16");
}

TEST_F(ActorWeights, RefusesWrongOffset) {
  Actor actor(configs_.learner, configs_.actor);
  WeightSnapshot s = learner_.snapshot();
  s.layout[1].offset += 1;
  expectRefused(actor, s, "starts at");
}

TEST_F(ActorWeights, RefusesWrongTensorCount) {
  Actor actor(configs_.learner, configs_.actor);
  WeightSnapshot s = learner_.snapshot();
  s.layout.pop_back();
  expectRefused(actor, s, "tensors");
}

TEST_F(ActorWeights, RefusesWrongDataSize) {
  Actor actor(configs_.learner, configs_.actor);
  WeightSnapshot s = learner_.snapshot();
  s.data.pop_back();
  expectRefused(actor, s, "values");
  s.data.push_back(0.f);
  s.data.push_back(0.f);
  expectRefused(actor, s, "values");
}

TEST_F(ActorWeights, RefusesNonFinite) {
  Actor actor(configs_.learner, configs_.actor);
  WeightSnapshot s = learner_.snapshot();
  const nn::TensorInfo* t = findTensor(s, "z2/merge.linear.weight");
  const size_t at = t ? t->offset + 1 : s.data.size() / 2;
  s.data[at] = std::numeric_limits<float>::quiet_NaN();
  expectRefused(actor, s, "not finite");
  s.data[at] = std::numeric_limits<float>::infinity();
  expectRefused(actor, s, "not finite");
}

TEST_F(ActorWeights, RefusesOlderOrEqualVersion) {
  Actor actor(configs_.learner, configs_.actor);
  WeightSnapshot s = learner_.snapshot();
  s.version = 0;  // equal to a fresh actor's
  expectRefused(actor, s, "not newer");
  s.version = 5;
  std::string error;
  ASSERT_TRUE(actor.loadWeights(s, &error)) << error;
  EXPECT_EQ(actor.version(), 5u);
  s.version = 5;
  expectRefused(actor, s, "not newer");
  s.version = 4;
  expectRefused(actor, s, "version");
}

TEST_F(ActorWeights, AcceptsNewerSnapshotAndUsesIt) {
  Actor actor(configs_.learner, configs_.actor);
  const DecisionCopy before = decide(actor, 21);
  const WeightSnapshot s = learner_.snapshot();
  ASSERT_EQ(s.version, static_cast<uint64_t>(learner_.updates()));
  std::string error;
  ASSERT_TRUE(actor.loadWeights(s, &error)) << error;
  EXPECT_EQ(actor.version(), 1u);
  // One update moved the weights, so the decision with the same noise moved too.
  const DecisionCopy after = decide(actor, 21);
  EXPECT_FALSE(before == after);
  Rng rng(21);
  checkDecision(actor.act(kObs, rng), 5, 7, 2.0);
  // The deterministic action is tanh(mu) of the new weights.
  std::vector<double> mu, ls;
  policyHeads(s, kObs, &mu, &ls);
  const Decision& d = actor.actDeterministic(kObs);
  EXPECT_NEAR(d.actions[0], std::tanh(mu[0]), 1e-6);
  EXPECT_NEAR(d.actions[1], std::tanh(mu[1]), 1e-6);
  // syncFrom gives the same actor as loading the snapshot.
  Actor synced(configs_.learner, configs_.actor);
  synced.syncFrom(learner_);
  EXPECT_EQ(synced.version(), 1u);
  EXPECT_TRUE(after == decide(synced, 21));
}

// The score each rule gives a candidate, recomputed from the decision's sorted values.
double ruleScore(Rule rule, const Decision& d, int l) {
  const int N = d.quantiles;
  const float* v = d.values.data() + static_cast<size_t>(l) * N;
  double m = 0, var = 0;
  for (int n = 0; n < N; ++n) m += v[n];
  m /= N;
  for (int n = 0; n < N; ++n) var += (v[n] - m) * (v[n] - m);
  switch (rule) {
    case Rule::kUcb:
      return m + d.lambda * std::sqrt(var / N);
    case Rule::kCvar: {
      const int k = cvarCount(d.riskLevel, N);
      double tail = 0;
      for (int n = 0; n < k; ++n) tail += v[n];
      return tail / k;
    }
    default:
      return m;
  }
}

// Each selection acts by its rule: sample takes one policy sample; ucb, mean and cvar take the
// best of L candidates by their own score (and say the lambda or risk level they scored with).
TEST(ActingRules, EachSelectionChoosesByItsOwnScore) {
  struct Case {
    Selection selection;
    Rule rule;
    int candidates;
    double lambda, riskLevel;
  };
  const Case cases[] = {{Selection::kSample, Rule::kSample, 1, 0.0, 0.0},
                        {Selection::kUcb, Rule::kUcb, 5, 2.0, 0.0},
                        {Selection::kMean, Rule::kMean, 5, 0.0, 0.0},
                        {Selection::kCvar, Rule::kCvar, 5, 0.0, 0.3}};
  for (const Case& k : cases) {
    SCOPED_TRACE(selectionName(k.selection));
    Configs c = smallConfigs(k.selection);
    c.actor.riskLevel = 0.3;
    Actor actor(c.learner, c.actor);
    EXPECT_EQ(ruleOf(k.selection), k.rule);
    for (uint64_t seed : {1, 2, 3, 4}) {
      Rng rng(seed);
      const Decision& d = actor.act(kObs, rng);
      ASSERT_EQ(d.rule, k.rule);
      ASSERT_EQ(d.candidates, k.candidates);
      EXPECT_EQ(d.lambda, k.lambda);
      EXPECT_EQ(d.riskLevel, k.riskLevel);
      int best = 0;
      for (int l = 0; l < d.candidates; ++l) {
        const double want = ruleScore(k.rule, d, l);
        EXPECT_NEAR(d.score[l], want, 1e-5 * (1 + std::abs(want))) << "candidate " << l;
        if (want > ruleScore(k.rule, d, best)) best = l;
      }
      EXPECT_EQ(d.chosen, best);
      EXPECT_EQ(d.action(), d.actions.data() + static_cast<size_t>(d.chosen) * 2);
    }
  }
}

// Different rules pick different candidates from the same samples: the rules are not one rule
// under several names. For every seed the ucb and cvar actors score the very same candidates and
// each chooses its own rule's best one, recomputed here: so they disagree exactly on the seeds
// where the two rules rank the candidates' best differently, and agree on all the others.
TEST(ActingRules, TheRulesDisagreeOnTheSameCandidates) {
  int ruleDisagreements = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(seed);
    Configs c = smallConfigs(Selection::kUcb);
    c.actor.lambda = 50.0;
    c.actor.riskLevel = 0.15;
    Actor ucbActor(c.learner, c.actor);
    Rng ucbRng(seed);
    const Decision& ucb = ucbActor.act(kObs, ucbRng);
    c.actor.selection = Selection::kCvar;
    Actor cvarActor(c.learner, c.actor);
    Rng cvarRng(seed);
    const Decision& cvar = cvarActor.act(kObs, cvarRng);
    ASSERT_EQ(DecisionCopy(ucb).actions, DecisionCopy(cvar).actions);
    ASSERT_EQ(DecisionCopy(ucb).values, DecisionCopy(cvar).values);
    // Each rule's best candidate (ties: the first), of the values both actors share.
    int bestUcb = 0, bestCvar = 0;
    for (int l = 1; l < ucb.candidates; ++l) {
      if (ruleScore(Rule::kUcb, ucb, l) > ruleScore(Rule::kUcb, ucb, bestUcb)) bestUcb = l;
      if (ruleScore(Rule::kCvar, cvar, l) > ruleScore(Rule::kCvar, cvar, bestCvar)) bestCvar = l;
    }
    EXPECT_EQ(ucb.chosen, bestUcb);
    EXPECT_EQ(cvar.chosen, bestCvar);
    EXPECT_EQ(ucb.chosen != cvar.chosen, bestUcb != bestCvar);
    ruleDisagreements += bestUcb != bestCvar;
  }
  // The seeds must hold candidates that tell the rules apart, or the test could not fail for an
  // actor that scores cvar by ucb.
  EXPECT_GT(ruleDisagreements, 0);
}

// Evaluation by candidates scores at the fixed midpoints whatever ucb_fractions says, by the
// selection's rule; with selection sample it is one policy sample. The deterministic action is
// one candidate, tanh(mu), whatever the selection.
TEST(ActingRules, EvaluationByCandidatesAndTheDeterministicAction) {
  for (Selection sel : {Selection::kSample, Selection::kUcb, Selection::kMean, Selection::kCvar}) {
    SCOPED_TRACE(selectionName(sel));
    Configs c = smallConfigs(sel);
    c.actor.fractions = Fractions::kSampled;
    Actor actor(c.learner, c.actor);
    Rng rng(6);
    const Decision& e = actor.actCandidates(kObs, rng);
    EXPECT_EQ(e.rule, ruleOf(sel));
    EXPECT_EQ(e.candidates, sel == Selection::kSample ? 1 : 5);
    for (int n = 0; n < e.quantiles; ++n)
      EXPECT_FLOAT_EQ(e.fractions[n], (n + 0.5f) / e.quantiles) << n;
    const Decision& d = actor.actDeterministic(kObs);
    EXPECT_EQ(d.rule, Rule::kDeterministic);
    EXPECT_EQ(d.candidates, 1);
    EXPECT_EQ(d.lambda, 0.0);
  }
}

// The variants' selections: ucb for iqn_ucb and e2dc, one sample for the others.
TEST(ActingRules, EachVariantsSelection) {
  const std::pair<Variant, Selection> want[] = {{Variant::kSac, Selection::kSample},
                                                {Variant::kIqn, Selection::kSample},
                                                {Variant::kIqnMtv, Selection::kSample},
                                                {Variant::kIqnUcb, Selection::kUcb},
                                                {Variant::kE2dc, Selection::kUcb}};
  for (const auto& w : want) {
    LearnerConfig lc;
    ActorConfig ac;
    ac.selection = Selection::kCvar;
    applyVariant(w.first, &lc, &ac);
    EXPECT_EQ(ac.selection, w.second) << variantName(w.first);
  }
}

TEST(ActingRules, ChangesBetweenDecisionsAndRefusesWhatTheCriticCannotScore) {
  LearnerConfig lc;
  lc.obsDim = 3;
  lc.actDim = 2;
  lc.hidden = 8;
  lc.embedDim = 4;
  ActorConfig ac;
  ac.candidates = 5;
  ac.numQuantiles = 8;
  Actor actor(lc, ac);
  Rng rng(1);
  const float obs[3] = {0.1f, -0.2f, 0.3f};
  EXPECT_EQ(actor.act(obs, rng).rule, Rule::kUcb);
  std::string error;
  ASSERT_TRUE(actor.setSelection(Selection::kCvar, 50, 0.2, &error)) << error;
  const Decision& d = actor.act(obs, rng);
  EXPECT_EQ(d.rule, Rule::kCvar);
  EXPECT_EQ(d.riskLevel, 0.2);
  EXPECT_EQ(d.lambda, 0.0);
  ASSERT_TRUE(actor.setSelection(Selection::kSample, 50, 0.2, &error)) << error;
  EXPECT_EQ(actor.act(obs, rng).candidates, 1);
  ASSERT_TRUE(actor.setSelection(Selection::kUcb, 50, 0.2, &error)) << error;
  EXPECT_EQ(actor.act(obs, rng).candidates, 5);
  EXPECT_FALSE(actor.setSelection(Selection::kUcb, 50, 0.0, &error));
  EXPECT_NE(error.find("risk_level"), std::string::npos) << error;
  EXPECT_EQ(actor.config().riskLevel, 0.2) << "a refused change changed something";

  lc.variant = Variant::kSac;
  lc.targetQuantiles = 1;
  ac.selection = Selection::kSample;
  Actor scalar(lc, ac);
  for (Selection needsQuantiles : {Selection::kUcb, Selection::kCvar}) {
    EXPECT_FALSE(scalar.setSelection(needsQuantiles, 1, 0.5, &error));
    EXPECT_NE(error.find("needs a quantile critic"), std::string::npos) << error;
    EXPECT_EQ(scalar.act(obs, rng).rule, Rule::kSample);  // unchanged
  }
  ASSERT_TRUE(scalar.setSelection(Selection::kMean, 1, 0.5, &error)) << error;
  EXPECT_EQ(scalar.act(obs, rng).rule, Rule::kMean);
  ac.selection = Selection::kCvar;
  EXPECT_THROW(Actor(lc, ac), std::invalid_argument);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
