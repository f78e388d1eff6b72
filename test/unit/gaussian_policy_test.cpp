#include "e2dc/rl/gaussian_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gradient_check.h"
#include "init_check.h"

namespace e2dc {
namespace rl {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

TEST(GaussianPolicy, GradientsMatchFiniteDifferences) {
  const int obs = 4, act = 3, H = 8, rows = 6;
  GaussianPolicy<double> policy(obs, act, H, rows);
  Rng rng(51);
  policy.init(rng);
  // Larger heads than the 1e-3 init so that tanh saturation and log_std matter.
  for (size_t i = 0; i < policy.params().size(); ++i)
    policy.params().value()[i] += rng.uniform(-0.5, 0.5);
  std::vector<double> o(rows * obs), eps(rows * act), a(rows * act), lp(rows), ra(rows * act),
      rl(rows);
  fillUniform(o.data(), o.size(), rng);
  for (auto& e : eps) e = rng.normal();
  fillUniform(ra.data(), ra.size(), rng);
  fillUniform(rl.data(), rl.size(), rng);
  auto loss = [&]() {
    policy.sample(o.data(), eps.data(), rows, a.data(), lp.data());
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += a[i] * ra[i];
    for (int i = 0; i < rows; ++i) s += lp[i] * rl[i];
    return s;
  };
  loss();
  policy.params().zeroGrad();
  policy.backward(ra.data(), rl.data(), rows);
  EXPECT_GRADIENT_OK(checkGradient(policy.params().value(), policy.params().grad(),
                                   policy.params().size(), loss, 1000, rng),
                     "policy parameters through action and log-probability");
}

// K samples per state from one trunk pass: the same actions and log-probabilities as sample() on
// each state written out K times with the same noise.
TEST(GaussianPolicy, SampleRepeatedMatchesSampleOnWrittenOutStates) {
  const int obs = 4, act = 3, H = 8, rows = 3, K = 4, n = rows * K;
  GaussianPolicy<double> policy(obs, act, H, n);
  Rng rng(53);
  policy.init(rng);
  for (size_t i = 0; i < policy.params().size(); ++i)
    policy.params().value()[i] += rng.uniform(-0.5, 0.5);
  std::vector<double> o(rows * obs), oK(n * obs), eps(n * act), a(n * act), lp(n), aK(n * act),
      lpK(n);
  fillUniform(o.data(), o.size(), rng);
  for (auto& e : eps) e = rng.normal();
  for (int r = 0; r < n; ++r)
    std::copy(o.begin() + (r / K) * obs, o.begin() + (r / K + 1) * obs, oK.begin() + r * obs);
  policy.sample(oK.data(), eps.data(), n, a.data(), lp.data());
  policy.sampleRepeated(o.data(), eps.data(), rows, K, aK.data(), lpK.data());
  for (int i = 0; i < n * act; ++i) EXPECT_NEAR(aK[i], a[i], 1e-14) << i;
  for (int i = 0; i < n; ++i) EXPECT_NEAR(lpK[i], lp[i], 1e-13) << i;
  // The K samples of a state differ (different noise).
  EXPECT_NE(aK[0], aK[act]);
  EXPECT_THROW(policy.backward(a.data(), lp.data(), rows), std::logic_error);
  EXPECT_THROW(policy.sampleRepeated(o.data(), eps.data(), rows, 0, aK.data(), lpK.data()),
               std::invalid_argument);
}

// A NaN mean or log_std shows in the action and the log-probability: neither the clamp nor the
// vectorised functions turn it into a number.
TEST(GaussianPolicy, NanHeadsGiveNanActionsAndLogProbabilities) {
  const int obs = 3, act = 2, H = 16, rows = 20, K = 3;
  for (const char* head : {"mean.bias", "log_std.bias"})
    for (bool repeated : {false, true}) {
      GaussianPolicy<float> policy(obs, act, H, rows * K);
      Rng rng(59);
      policy.init(rng);
      for (const auto& t : policy.params().layout())
        if (t.name == head) policy.params().value()[t.offset] = std::nanf("");
      std::vector<float> o(rows * obs, 0.5f), eps(rows * K * act, 0.3f), a(rows * K * act),
          lp(rows * K);
      if (repeated)
        policy.sampleRepeated(o.data(), eps.data(), rows, K, a.data(), lp.data());
      else
        policy.sample(o.data(), eps.data(), rows, a.data(), lp.data());
      for (int r = 0; r < rows * (repeated ? K : 1); ++r) {
        EXPECT_TRUE(std::isnan(lp[r])) << head << ", sample " << r;
        EXPECT_TRUE(std::isnan(a[r * act])) << head << ", sample " << r;
        EXPECT_FALSE(std::isnan(a[r * act + 1])) << head << ", sample " << r;
      }
    }
}

// log pi(a|s) for a one-dimensional policy against the density of a = tanh(z), z ~ N(mu, sigma),
// obtained numerically from its CDF P(A <= a) = Phi((atanh(a) - mu) / sigma).
TEST(GaussianPolicy, LogDensityMatchesNumericalDensity) {
  GaussianPolicy<double> policy(1, 1, 4, 1);
  Rng rng(61);
  policy.init(rng);
  for (size_t i = 0; i < policy.params().size(); ++i)
    policy.params().value()[i] = rng.uniform(-0.5, 0.5);
  const double obs[1] = {0.3};
  // Recover mu and sigma from two samples: z = mu + sigma * eps.
  double a0, a1, lp;
  const double e0[1] = {0.0}, e1[1] = {1.0};
  policy.sample(obs, e0, 1, &a0, &lp);
  policy.sample(obs, e1, 1, &a1, &lp);
  const double mu = std::atanh(a0), sigma = std::atanh(a1) - mu;
  ASSERT_GT(sigma, 0.0);
  auto cdf = [&](double a) {
    return 0.5 * std::erfc(-(std::atanh(a) - mu) / (sigma * std::sqrt(2.0)));
  };
  for (double eps : {-1.5, -0.4, 0.2, 0.9, 1.7}) {
    double a, logp;
    const double e[1] = {eps};
    policy.sample(obs, e, 1, &a, &logp);
    const double h = 1e-6;
    const double density = (cdf(a + h) - cdf(a - h)) / (2 * h);
    // The 1e-6 inside log(1 - tanh^2 + 1e-6) shifts the density by a relative ~1e-6/(1-a^2).
    EXPECT_NEAR(std::exp(logp), density, 1e-4 * density) << "eps " << eps;
  }
}

TEST(GaussianPolicy, DeterministicActionIsTanhOfMean) {
  GaussianPolicy<double> policy(2, 2, 4, 1);
  Rng rng(71);
  policy.init(rng);
  for (size_t i = 0; i < policy.params().size(); ++i)
    policy.params().value()[i] = rng.uniform(-1, 1);
  const double obs[2] = {0.5, -0.2}, zero[2] = {0, 0};
  double det[2], sampled[2], lp;
  policy.deterministic(obs, 1, det);
  policy.sample(obs, zero, 1, sampled, &lp);
  EXPECT_DOUBLE_EQ(det[0], sampled[0]);
  EXPECT_DOUBLE_EQ(det[1], sampled[1]);
  EXPECT_LT(std::fabs(det[0]), 1.0);
}

// rlkit's fanin_init reads fan-in as weight.size(0), the output width: both hidden layers draw
// from U(+-1/sqrt(hidden)) whatever obs_dim is (here 11, Hopper's, with hidden 256); biases 0.1;
// the heads U(+-1e-3).
TEST(GaussianPolicy, InitialisationIsRlkitFaninInit) {
  GaussianPolicy<double> policy(11, 3, 256, 1);
  Rng rng(3);
  policy.init(rng);
  const auto& p = policy.params();
  e2dc::testing::expectUniformInit(p, "l1.weight", 1.0 / 16);
  e2dc::testing::expectUniformInit(p, "l2.weight", 1.0 / 16);
  e2dc::testing::expectConstantInit(p, "l1.bias", 0.1);
  e2dc::testing::expectConstantInit(p, "l2.bias", 0.1);
  for (const char* head : {"mean.weight", "mean.bias", "log_std.weight", "log_std.bias"})
    e2dc::testing::expectUniformInit(p, head, 1e-3);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
