#include "e2dc/rl/scalar_critic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "gradient_check.h"
#include "init_check.h"

namespace e2dc {
namespace rl {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

TEST(ScalarCritic, GradientsMatchFiniteDifferences) {
  const int obs = 4, act = 2, H = 7, n = 6;
  ScalarCritic<double> critic(obs, act, H, n);
  Rng rng(41);
  critic.init(rng);
  std::vector<double> sa(n * (obs + act)), out(n), r(n), dSa(sa.size());
  fillUniform(sa.data(), sa.size(), rng);
  fillUniform(r.data(), r.size(), rng);
  auto loss = [&]() {
    critic.forward(sa.data(), nullptr, n, 1, out.data());
    double s = 0;
    for (int i = 0; i < n; ++i) s += out[i] * r[i];
    return s;
  };
  loss();
  critic.params().zeroGrad();
  critic.backward(r.data(), true, dSa.data());
  EXPECT_GRADIENT_OK(checkGradient(critic.params().value(), critic.params().grad(),
                                   critic.params().size(), loss, 1000, rng),
                     "scalar critic parameters");
  EXPECT_GRADIENT_OK(checkGradient(sa.data(), dSa.data(), sa.size(), loss, 100, rng),
                     "scalar critic input");
}

TEST(ScalarCritic, TakesOneValuePerRow) {
  ScalarCritic<double> critic(2, 1, 4, 3);
  std::vector<double> sa(9), out(6);
  EXPECT_THROW(critic.forward(sa.data(), nullptr, 3, 2, out.data()), std::invalid_argument);
}

TEST(ScalarCritic, EvaluateRepeatedMatchesForwardOnWrittenOutRows) {
  const int obs = 4, act = 2, H = 7, nObs = 3, repeats = 2, n = nObs * repeats, D = obs + act;
  ScalarCritic<double> critic(obs, act, H, n);
  Rng rng(43);
  critic.init(rng);
  critic.prepareRepeated(nObs, repeats);
  std::vector<double> o(nObs * obs), a(n * act), sa(n * D), want(n), got(n), dSa(sa.size());
  fillUniform(o.data(), o.size(), rng);
  fillUniform(a.data(), a.size(), rng);
  for (int r = 0; r < n; ++r) {
    std::copy(o.begin() + (r / repeats) * obs, o.begin() + (r / repeats + 1) * obs,
              sa.begin() + r * D);
    std::copy(a.begin() + r * act, a.begin() + (r + 1) * act, sa.begin() + r * D + obs);
  }
  critic.forward(sa.data(), nullptr, n, 1, want.data());
  critic.evaluateRepeated(o.data(), a.data(), nObs, repeats, nullptr, 1, got.data());
  for (int i = 0; i < n; ++i) EXPECT_NEAR(got[i], want[i], 1e-14) << i;
  // Nothing kept for a backward; a forward() after it makes one possible again.
  EXPECT_THROW(critic.backward(got.data(), true, dSa.data()), std::logic_error);
  EXPECT_THROW(critic.evaluateRepeated(o.data(), a.data(), nObs, repeats, nullptr, 2, got.data()),
               std::invalid_argument);
  critic.forward(sa.data(), nullptr, n, 1, want.data());
  EXPECT_NO_THROW(critic.backward(got.data(), true, dSa.data()));
}

// rlkit's FlattenMlp (plain SAC's Q-network): fanin_init on the hidden layers (bound 1/sqrt of
// the output width), biases 0.1, the last layer U(+-3e-3).
TEST(ScalarCritic, InitialisationIsRlkitFlattenMlp) {
  ScalarCritic<double> critic(17, 6, 256, 1);
  Rng rng(4);
  critic.init(rng);
  const auto& p = critic.params();
  e2dc::testing::expectUniformInit(p, "l1.weight", 1.0 / 16);
  e2dc::testing::expectUniformInit(p, "l2.weight", 1.0 / 16);
  e2dc::testing::expectConstantInit(p, "l1.bias", 0.1);
  e2dc::testing::expectConstantInit(p, "l2.bias", 0.1);
  e2dc::testing::expectUniformInit(p, "out.weight", 3e-3);
  // Only one bias: inside the bound (a single draw says nothing about the range).
  e2dc::testing::expectUniformInit(p, "out.bias", 3e-3);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
