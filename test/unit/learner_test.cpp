#include "e2dc/rl/learner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "e2dc/rl/quantile_critic.h"
#include "e2dc/rl/quantile_loss.h"
#include "gradient_check.h"

namespace e2dc {
namespace rl {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

LearnerConfig smallConfig(Variant v) {
  LearnerConfig c;
  applyVariant(v, &c, nullptr);
  c.obsDim = 3;
  c.actDim = 2;
  c.hidden = 8;
  c.embedDim = 6;
  c.batchSize = 5;
  c.numQuantiles = 4;
  if (isDistributional(v)) {
    c.targetQuantiles = 3;
    c.targetActions = v == Variant::kIqn || v == Variant::kIqnUcb ? 1 : 2;
  }
  c.seed = 7;
  return c;
}

// A batch that owns its arrays.
struct OwnedBatch {
  std::vector<double> obs, act, rew, next, term;
  Batch<double> view;
  OwnedBatch(int B, int O, int A, Rng& rng) : obs(B * O), act(B * A), rew(B), next(B * O), term(B) {
    fillUniform(obs.data(), obs.size(), rng);
    fillUniform(act.data(), act.size(), rng, -0.9, 0.9);
    fillUniform(rew.data(), rew.size(), rng);
    fillUniform(next.data(), next.size(), rng);
    for (int b = 0; b < B; ++b) term[b] = b == 1 ? 1.0 : 0.0;
    view = {B, obs.data(), act.data(), rew.data(), next.data(), term.data()};
  }
};

// Moves the freshly initialised parameters (LayerNorm 1/0, tiny policy heads) somewhere generic.
void perturb(nn::ParamSet<double>& p, Rng& rng, double s) {
  for (size_t i = 0; i < p.size(); ++i) p.value()[i] += rng.uniform(-s, s);
}

class LearnerGradient : public ::testing::TestWithParam<Variant> {};

TEST_P(LearnerGradient, CriticLossMatchesFiniteDifferences) {
  const LearnerConfig c = smallConfig(GetParam());
  Learner<double> learner(c);
  Rng rng(3);
  perturb(learner.critic(0).params(), rng, 0.2);
  OwnedBatch batch(c.batchSize, c.obsDim, c.actDim, rng);
  auto& noise = learner.noise();
  learner.drawNoise(&noise);
  learner.computeTarget(batch.view, noise, 0.3);
  const auto atoms = learner.targetAtoms();
  const auto weights = learner.targetWeights();
  auto loss = [&]() {
    return learner.criticLossAndGrad(0, batch.view, noise.predTau.data(), atoms.data(),
                                     weights.data());
  };
  loss();
  nn::ParamSet<double>& p = learner.critic(0).params();
  const std::vector<double> grad(p.grad(), p.grad() + p.size());
  EXPECT_GRADIENT_OK(checkGradient(p.value(), grad.data(), p.size(), loss, 1500, rng),
                     "critic loss wrt critic parameters, variant " + variantName(GetParam()));
}

TEST_P(LearnerGradient, PolicyLossThroughCriticsMatchesFiniteDifferences) {
  const LearnerConfig c = smallConfig(GetParam());
  Learner<double> learner(c);
  Rng rng(4);
  perturb(learner.policy().params(), rng, 0.3);
  perturb(learner.critic(0).params(), rng, 0.2);
  perturb(learner.critic(1).params(), rng, 0.2);
  OwnedBatch batch(c.batchSize, c.obsDim, c.actDim, rng);
  auto& noise = learner.noise();
  learner.drawNoise(&noise);
  auto loss = [&]() {
    return learner.policyLossAndGrad(batch.obs.data(), noise.policyEps.data(),
                                     noise.policyTau.data(), noise.policyW.data(), 0.2);
  };
  loss();
  nn::ParamSet<double>& p = learner.policy().params();
  const std::vector<double> grad(p.grad(), p.grad() + p.size());
  EXPECT_GRADIENT_OK(checkGradient(p.value(), grad.data(), p.size(), loss, 1500, rng),
                     "policy loss wrt policy parameters, variant " + variantName(GetParam()));
  // The critics' gradients are not touched by the policy loss.
  for (int k = 0; k < 2; ++k) {
    const auto& cp = learner.critic(k).params();
    for (size_t i = 0; i < cp.size(); ++i) ASSERT_EQ(cp.grad()[i], 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, LearnerGradient,
                         ::testing::Values(Variant::kSac, Variant::kIqn, Variant::kE2dc),
                         [](const ::testing::TestParamInfo<Variant>& i) {
                           return variantName(i.param);
                         });

// Checks the temperature loss at log_alpha = log 0.3 against its closed form and its gradient
// against central differences; returns the gradient.
double temperatureGradient(Variant v, double expectLoss(double alpha, double mean)) {
  Learner<double> learner(smallConfig(v));
  learner.setLogAlpha(std::log(0.3));
  const double logProb[] = {-1.2, 0.4, -2.5, 0.1, -0.7};
  double grad = 0;
  const double l0 = learner.alphaLossAndGrad(logProb, 5, &grad);
  // H_target = -actDim = -2.
  const double mean = (-1.2 + 0.4 - 2.5 + 0.1 - 0.7) / 5 - 2;
  EXPECT_NEAR(l0, expectLoss(0.3, mean), 1e-12);
  const double h = 1e-6, la = learner.logAlpha();
  learner.setLogAlpha(la + h);
  const double up = learner.alphaLossAndGrad(logProb, 5, nullptr);
  learner.setLogAlpha(la - h);
  const double down = learner.alphaLossAndGrad(logProb, 5, nullptr);
  EXPECT_NEAR(grad, (up - down) / (2 * h), 1e-8);
  return grad;
}

// DSAC (rlkit/torch/dsac/dsac.py): loss = -mean(exp(log_alpha) * (log pi + H)), log pi constant;
// its gradient over log_alpha is alpha times rlkit SAC's.
TEST(Learner, TemperatureLossIsDsacsForDistributionalVariants) {
  const double mean = (-1.2 + 0.4 - 2.5 + 0.1 - 0.7) / 5 - 2;
  for (Variant v : {Variant::kIqn, Variant::kIqnMtv, Variant::kIqnUcb, Variant::kE2dc}) {
    EXPECT_EQ(smallConfig(v).temperatureLoss, TemperatureLoss::kDsac) << variantName(v);
    const double g = temperatureGradient(v, [](double a, double m) { return -a * m; });
    EXPECT_NEAR(g, -0.3 * mean, 1e-12) << variantName(v);
  }
}

// rlkit's plain SAC: loss = -mean(log_alpha * (log pi + H)).
TEST(Learner, TemperatureLossIsRlkitSacsForTheSacVariant) {
  const double mean = (-1.2 + 0.4 - 2.5 + 0.1 - 0.7) / 5 - 2;
  EXPECT_EQ(smallConfig(Variant::kSac).temperatureLoss, TemperatureLoss::kSac);
  const double g =
      temperatureGradient(Variant::kSac, [](double a, double m) { return -std::log(a) * m; });
  EXPECT_NEAR(g, -mean, 1e-12);
}

// Both references start the automatic temperature at log_alpha = 0; a fixed one is `alpha`.
TEST(Learner, AutomaticTemperatureStartsAtOneAndFixedAtAlpha) {
  for (Variant v : {Variant::kSac, Variant::kIqn, Variant::kE2dc}) {
    LearnerConfig c = smallConfig(v);
    EXPECT_TRUE(c.autoAlpha);
    EXPECT_EQ(Learner<double>(c).alpha(), 1.0) << variantName(v);
    c.autoAlpha = false;
    EXPECT_DOUBLE_EQ(Learner<double>(c).alpha(), 0.2) << variantName(v);
    c.autoAlpha = true;
    c.initialAlpha = 0.5;
    EXPECT_DOUBLE_EQ(Learner<double>(c).alpha(), 0.5) << variantName(v);
  }
}

// The multi-sample target, built here by hand from the target networks on the (s', a'_k) rows
// written out: atoms r + gamma (1 - d) (min of the target critics at each fraction -
// alpha log pi(a'_k|s')), weighted by the fractions' own weights / K. With K = 1 (iqn) it is the
// IQN/DSAC target; sac (a scalar critic, the policy itself as target policy) is given K = 2 too.
// The learner's state part of the first layers runs once per s', so the values
// agree to the rounding of a split sum.
TEST(Learner, MtvTargetIsBuiltFromKActionsPerNextState) {
  for (Variant v : {Variant::kIqn, Variant::kE2dc, Variant::kSac}) {
    LearnerConfig c = smallConfig(v);
    if (v == Variant::kSac) c.targetActions = 2;
    ASSERT_EQ(c.targetActions, v == Variant::kIqn ? 1 : 2);
    Learner<double> learner(c);
    GaussianPolicy<double>& used = c.targetPolicy ? learner.targetPolicy() : learner.policy();
    Rng rng(5);
    perturb(learner.targetCritic(0).params(), rng, 0.2);
    perturb(learner.targetCritic(1).params(), rng, 0.2);
    perturb(used.params(), rng, 0.2);
    OwnedBatch batch(c.batchSize, c.obsDim, c.actDim, rng);
    auto& noise = learner.noise();
    learner.drawNoise(&noise);
    const double alpha = 0.25;
    learner.computeTarget(batch.view, noise, alpha);
    const int B = c.batchSize, K = c.targetActions, M = c.targetQuantiles, O = c.obsDim,
              A = c.actDim, BK = B * K;
    std::vector<double> next(BK * O), a(BK * A), lp(BK), sa(BK * (O + A)), z1(BK * M), z2(BK * M);
    for (int r = 0; r < BK; ++r)
      std::copy(batch.next.begin() + (r / K) * O, batch.next.begin() + (r / K + 1) * O,
                next.begin() + r * O);
    GaussianPolicy<double> policy(O, A, c.hidden, BK);
    policy.params().copyFrom(used.params());
    policy.sample(next.data(), noise.targetEps.data(), BK, a.data(), lp.data());
    for (int r = 0; r < BK; ++r) {
      for (int i = 0; i < O; ++i) sa[r * (O + A) + i] = next[r * O + i];
      for (int i = 0; i < A; ++i) sa[r * (O + A) + O + i] = a[r * A + i];
    }
    learner.targetCritic(0).forward(sa.data(), noise.targetTau.data(), BK, M, z1.data());
    learner.targetCritic(1).forward(sa.data(), noise.targetTau.data(), BK, M, z2.data());
    for (int r = 0; r < BK; ++r) {
      const int b = r / K;
      for (int j = 0; j < M; ++j) {
        const double z = std::min(z1[r * M + j], z2[r * M + j]);
        const double want = batch.rew[b] + c.gamma * (1 - batch.term[b]) * (z - alpha * lp[r]);
        EXPECT_NEAR(learner.targetAtoms()[r * M + j], want, 1e-12)
            << variantName(v) << " row " << r << " j " << j;
        EXPECT_DOUBLE_EQ(learner.targetWeights()[r * M + j], noise.targetW[r * M + j] / K);
      }
    }
    // A terminal transition's atoms are its reward alone.
    for (int j = 0; j < K * M; ++j) EXPECT_EQ(learner.targetAtoms()[K * M + j], batch.rew[1]);
  }
}

// K copies of the same next action with the same fractions pool into the same distribution as one:
// the atoms repeat with weights divided by K, so the critic loss is unchanged.
TEST(Learner, MtvPoolsActionsWithWeightsOverK) {
  LearnerConfig c1 = smallConfig(Variant::kIqn), c3 = c1;
  c3.targetActions = 3;
  Learner<double> one(c1), three(c3);
  Rng rng(6);
  OwnedBatch batch(c1.batchSize, c1.obsDim, c1.actDim, rng);
  auto& n1 = one.noise();
  auto& n3 = three.noise();
  one.drawNoise(&n1);
  three.drawNoise(&n3);
  const int B = c1.batchSize, M = c1.targetQuantiles, A = c1.actDim, N = c1.numQuantiles;
  for (int b = 0; b < B; ++b)
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < A; ++d) n3.targetEps[(b * 3 + k) * A + d] = n1.targetEps[b * A + d];
      for (int j = 0; j < M; ++j) {
        n3.targetTau[(b * 3 + k) * M + j] = n1.targetTau[b * M + j];
        n3.targetW[(b * 3 + k) * M + j] = n1.targetW[b * M + j];
      }
    }
  n3.predTau = n1.predTau;
  one.computeTarget(batch.view, n1, 0.2);
  three.computeTarget(batch.view, n3, 0.2);
  for (int b = 0; b < B; ++b)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < M; ++j) {
        // Equal up to the rounding of matrix products over a different number of rows.
        EXPECT_NEAR(three.targetAtoms()[(b * 3 + k) * M + j], one.targetAtoms()[b * M + j], 1e-12);
        EXPECT_DOUBLE_EQ(three.targetWeights()[(b * 3 + k) * M + j],
                         one.targetWeights()[b * M + j] / 3);
      }
  const double l1 = one.criticLossAndGrad(0, batch.view, n1.predTau.data(),
                                          one.targetAtoms().data(), one.targetWeights().data());
  const double l3 = three.criticLossAndGrad(
      0, batch.view, n3.predTau.data(), three.targetAtoms().data(), three.targetWeights().data());
  EXPECT_NEAR(l1, l3, 1e-12 * std::fabs(l1));
  (void)N;
}

TEST(Learner, UpdateIsDeterministicForASeedAndChangesEveryNetwork) {
  const LearnerConfig c = smallConfig(Variant::kE2dc);
  Learner<double> a(c), b(c);
  Rng rng(8);
  OwnedBatch batch(c.batchSize, c.obsDim, c.actDim, rng);
  const std::vector<double> before(a.policy().params().value(),
                                   a.policy().params().value() + a.policy().params().size());
  const std::vector<double> tBefore(
      a.targetCritic(0).params().value(),
      a.targetCritic(0).params().value() + a.targetCritic(0).params().size());
  for (int i = 0; i < 3; ++i) {
    UpdateStats sa = a.update(batch.view), sb = b.update(batch.view);
    EXPECT_EQ(sa.criticLoss[0], sb.criticLoss[0]);
    EXPECT_EQ(sa.policyLoss, sb.policyLoss);
    EXPECT_TRUE(std::isfinite(sa.criticLoss[1]));
  }
  EXPECT_EQ(a.updates(), 3);
  const auto& pa = a.policy().params();
  const auto& pb = b.policy().params();
  for (size_t i = 0; i < pa.size(); ++i) ASSERT_EQ(pa.value()[i], pb.value()[i]);
  size_t changed = 0;
  for (size_t i = 0; i < pa.size(); ++i) changed += pa.value()[i] != before[i];
  EXPECT_GT(changed, pa.size() / 2);
  // Targets moved by Polyak averaging: a small step towards the online critic.
  size_t tChanged = 0;
  const auto& tp = a.targetCritic(0).params();
  for (size_t i = 0; i < tp.size(); ++i) tChanged += tp.value()[i] != tBefore[i];
  EXPECT_GT(tChanged, tp.size() / 2);
  EXPECT_NE(a.alpha(), c.alpha) << "auto temperature was stepped";
}

TEST(Learner, TiledAndUntiledCriticsGiveTheSameUpdateToRounding) {
  LearnerConfig c = smallConfig(Variant::kE2dc);
  c.batchSize = 7;
  Learner<double> whole(c), tiled(c);
  whole.setCriticTileRows(0);
  // Two base rows per tile in the online critics (N 4), three in the targets (M 3), remainders.
  tiled.setCriticTileRows(2 * c.numQuantiles + 1);
  Rng rng(8);
  OwnedBatch batch(c.batchSize, c.obsDim, c.actDim, rng);
  for (int i = 0; i < 3; ++i) {
    const UpdateStats sw = whole.update(batch.view), st = tiled.update(batch.view);
    EXPECT_NEAR(st.criticLoss[0], sw.criticLoss[0], 1e-12 * std::fabs(sw.criticLoss[0]));
    EXPECT_NEAR(st.policyLoss, sw.policyLoss, 1e-12 * std::fabs(sw.policyLoss));
  }
  auto expectClose = [](const nn::ParamSet<double>& a, const nn::ParamSet<double>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a.value()[i], b.value()[i], 1e-12);
  };
  expectClose(tiled.policy().params(), whole.policy().params());
  for (int k = 0; k < 2; ++k) {
    expectClose(tiled.critic(k).params(), whole.critic(k).params());
    expectClose(tiled.targetCritic(k).params(), whole.targetCritic(k).params());
  }
}

TEST(Learner, RefusesBadConfigurationsAndBatches) {
  LearnerConfig c = smallConfig(Variant::kE2dc);
  c.batchSize = 0;
  try {
    Learner<double> l(c);
    FAIL() << "batch_size 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("batch_size"), std::string::npos) << e.what();
  }
  Learner<double> l(smallConfig(Variant::kE2dc));
  Rng rng(1);
  OwnedBatch small(2, 3, 2, rng);
  EXPECT_THROW(l.update(small.view), std::invalid_argument);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
