// Tests of UCB candidate selection (selectUcb) and of the acting side built on it (Actor): the
// decision's structure, its determinism, and which weight snapshots it takes.
#include "e2dc/rl/ucb_selector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "e2dc/rl/actor.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/quantile_critic.h"

namespace e2dc {
namespace rl {
namespace {

// Three candidates of four quantiles each:
//   c0 = [3, 3, 3, 3]: mean 3,   std 0
//   c1 = [0, 4, 0, 4]: mean 2,   std sqrt((4+4+4+4)/4) = 2 (the sample std would be 2.309)
//   c2 = [1, 2, 3, 4]: mean 2.5, std sqrt((2.25+0.25+0.25+2.25)/4) = sqrt(1.25) = 1.1180340
// With lambda = 1 the scores are 3, 4, 3.618: c1 wins although c0 has the highest mean.
const double kQ[12] = {3, 3, 3, 3, 0, 4, 0, 4, 1, 2, 3, 4};

TEST(SelectUcb, MeanStdAndArgmaxOfScore) {
  double mean[3], sd[3], score[3];
  const int chosen = selectUcb(kQ, 3, 4, 1.0, mean, sd, score);
  EXPECT_EQ(chosen, 1);
  EXPECT_DOUBLE_EQ(mean[0], 3.0);
  EXPECT_DOUBLE_EQ(mean[1], 2.0);
  EXPECT_DOUBLE_EQ(mean[2], 2.5);
  EXPECT_DOUBLE_EQ(sd[0], 0.0);
  EXPECT_DOUBLE_EQ(sd[1], 2.0);
  EXPECT_NEAR(sd[2], 1.1180339887498949, 1e-14);
  EXPECT_DOUBLE_EQ(score[0], 3.0);
  EXPECT_DOUBLE_EQ(score[1], 4.0);
  EXPECT_NEAR(score[2], 3.6180339887498949, 1e-14);
}

TEST(SelectUcb, LambdaZeroPicksHighestMean) {
  double mean[3], sd[3], score[3];
  EXPECT_EQ(selectUcb(kQ, 3, 4, 0.0, mean, sd, score), 0);
  for (int l = 0; l < 3; ++l) EXPECT_DOUBLE_EQ(score[l], mean[l]);
  // A small lambda still favours the mean (0.4: 3, 2.8, 2.947), a larger one the spread.
  EXPECT_EQ(selectUcb(kQ, 3, 4, 0.4, mean, sd, score), 0);
  EXPECT_EQ(selectUcb(kQ, 3, 4, 50.0, mean, sd, score), 1);
  // Negative lambda (risk averse) prefers the certain candidate.
  EXPECT_EQ(selectUcb(kQ, 3, 4, -1.0, mean, sd, score), 0);
}

TEST(SelectUcb, FloatAndSingleCandidate) {
  const float q[5] = {-1.f, 0.f, 1.f, 2.f, 3.f};  // mean 1, std sqrt(2)
  float mean, sd, score;
  EXPECT_EQ(selectUcb(q, 1, 5, 2.0, &mean, &sd, &score), 0);
  EXPECT_FLOAT_EQ(mean, 1.f);
  EXPECT_FLOAT_EQ(sd, std::sqrt(2.f));
  EXPECT_FLOAT_EQ(score, 1.f + 2.f * std::sqrt(2.f));
}

TEST(SelectUcb, TiesGoToTheFirst) {
  // c0 mean 1; c1 and c2 both mean 3, std 0: tie between 1 and 2 -> 1.
  const double q[6] = {1, 1, 3, 3, 3, 3};
  double mean[3], sd[3], score[3];
  EXPECT_EQ(selectUcb(q, 3, 2, 5.0, mean, sd, score), 1);
  // c0 = [2, 4] (mean 3, std 1) and c1 = [1, 5] (mean 3, std 2) tie at lambda 0 -> 0.
  const double r[4] = {2, 4, 1, 5};
  EXPECT_EQ(selectUcb(r, 2, 2, 0.0, mean, sd, score), 0);
  EXPECT_EQ(selectUcb(r, 2, 2, 0.1, mean, sd, score), 1);
  // All equal -> 0.
  const double s[6] = {7, 7, 7, 7, 7, 7};
  EXPECT_EQ(selectUcb(s, 3, 2, 1.0, mean, sd, score), 0);
}

// ----------------------------------------------------------------------------------------------
// Actor.

struct Configs {
  LearnerConfig learner;
  ActorConfig actor;
};

Configs smallConfigs(bool ucb = true) {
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
  if (!ucb) c.actor.ucb = false;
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

TEST(Actor, WithoutUcbOneCandidate) {
  Configs c = smallConfigs(false);
  Actor actor(c.learner, c.actor);
  Rng rng(4);
  const Decision& d = actor.act(kObs, rng);
  // Without UCB the score is the mean (lambda is not used).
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
  c.actor.fractions = UcbFractions::kSampled;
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
      if (n > 0) EXPECT_LE(d.fractions[n - 1], d.fractions[n]);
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
  EXPECT_EQ(c.actor.fractions, UcbFractions::kFixed);
  Actor fixed(c.learner, c.actor);
  c.actor.fractions = UcbFractions::kSampled;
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

}  // namespace
}  // namespace rl
}  // namespace e2dc

namespace e2dc {
namespace rl {
namespace {

// Three candidates of four ascending quantiles each:
//   c0 = [-10, 10, 10, 10]: mean 5, std sqrt(75) = 8.660, lowest quarter -10, lowest half 0
//   c1 = [2, 2, 2, 2]:      mean 2, std 0,                lowest quarter 2,   lowest half 2
//   c2 = [0, 4, 4, 4]:      mean 3, std sqrt(3) = 1.732,  lowest quarter 0,   lowest half 2
const double kRisky[12] = {-10, 10, 10, 10, 2, 2, 2, 2, 0, 4, 4, 4};

int choose(Selection rule, double lambda, double level, double* score) {
  double mean[3], sd[3];
  return selectCandidate(rule, kRisky, 3, 4, lambda, level, mean, sd, score);
}

TEST(SelectCandidate, EachRuleAgainstHandComputedChoices) {
  double score[3];
  EXPECT_EQ(choose(Selection::kMean, 0, 0, score), 0);
  EXPECT_DOUBLE_EQ(score[2], 3.0);
  EXPECT_EQ(choose(Selection::kUcb, 1.0, 0, score), 0);
  EXPECT_NEAR(score[0], 5 + std::sqrt(75.0), 1e-12);
  EXPECT_EQ(choose(Selection::kUcb, -1.0, 0, score), 1);  // a pessimistic lambda: 5 - 8.66 < 2
  // The risk-averse robot avoids c0's bad tail.
  EXPECT_EQ(choose(Selection::kCvar, 0, 0.25, score), 1);
  EXPECT_DOUBLE_EQ(score[0], -10.0);
  EXPECT_DOUBLE_EQ(score[1], 2.0);
  EXPECT_DOUBLE_EQ(score[2], 0.0);
  EXPECT_EQ(choose(Selection::kCvar, 0, 0.5, score), 1);  // c1 and c2 tie at 2: the first
  EXPECT_DOUBLE_EQ(score[0], 0.0);
  EXPECT_DOUBLE_EQ(score[2], 2.0);
  EXPECT_EQ(choose(Selection::kCvar, 0, 1.0, score), 0);  // level 1 is the mean
  EXPECT_DOUBLE_EQ(score[0], 5.0);
}

TEST(SelectCandidate, CvarCountRoundsUp) {
  EXPECT_EQ(cvarCount(0.25, 4), 1);
  EXPECT_EQ(cvarCount(0.3, 4), 2);
  EXPECT_EQ(cvarCount(1e-6, 64), 1);
  EXPECT_EQ(cvarCount(1.0, 64), 64);
  EXPECT_EQ(cvarCount(0.1, 10), 1);  // 0.1 * 10 is 1 up to rounding, not 2
}

TEST(ActorSelection, ChangesBetweenDecisionsAndRefusesWhatTheCriticCannotScore) {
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
  ASSERT_TRUE(actor.setSelection(true, Selection::kCvar, 50, 0.2, &error)) << error;
  const Decision& d = actor.act(obs, rng);
  EXPECT_EQ(d.rule, Rule::kCvar);
  EXPECT_EQ(d.riskLevel, 0.2);
  EXPECT_EQ(d.lambda, 0.0);
  ASSERT_TRUE(actor.setSelection(false, Selection::kUcb, 50, 0.2, &error)) << error;
  EXPECT_EQ(actor.act(obs, rng).candidates, 1);
  ASSERT_TRUE(actor.setSelection(true, Selection::kUcb, 50, 0.2, &error)) << error;
  EXPECT_EQ(actor.act(obs, rng).candidates, 5);

  lc.variant = Variant::kSac;
  lc.targetQuantiles = 1;
  ac.ucb = false;
  Actor scalar(lc, ac);
  EXPECT_FALSE(scalar.setSelection(true, Selection::kCvar, 1, 0.5, &error));
  EXPECT_NE(error.find("quantile critic"), std::string::npos) << error;
  EXPECT_EQ(scalar.act(obs, rng).rule, Rule::kSample);  // unchanged
  ASSERT_TRUE(scalar.setSelection(true, Selection::kMean, 1, 0.5, &error)) << error;
  EXPECT_EQ(scalar.act(obs, rng).rule, Rule::kMean);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
