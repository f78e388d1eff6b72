#include "e2dc/nn/layer_norm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "e2dc/nn/activations.h"
#include "gradient_check.h"

namespace e2dc {
namespace nn {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

TEST(LayerNorm, NormalisesEachRow) {
  ParamSet<double> ps;
  LayerNorm<double> ln(&ps, "ln", 4, Activation::kNone);
  ps.finalize();
  ln.init();
  std::vector<double> x = {1, 2, 3, 4, -2, 0, 0, 2}, rstd(2), y(8);
  ln.forward(x.data(), rstd.data(), 2, y.data());
  // Row 0: mean 2.5, var 1.25.
  const double s0 = 1 / std::sqrt(1.25 + 1e-5);
  EXPECT_NEAR(y[0], -1.5 * s0, 1e-12);
  EXPECT_NEAR(y[3], 1.5 * s0, 1e-12);
  // Row 1: mean 0, var 2.
  const double s1 = 1 / std::sqrt(2 + 1e-5);
  EXPECT_NEAR(y[4], -2 * s1, 1e-12);
  EXPECT_NEAR(rstd[1], s1, 1e-12);
}

class LayerNormGradient : public ::testing::TestWithParam<Activation> {};

TEST_P(LayerNormGradient, MatchesFiniteDifferences) {
  const int dim = 6, rows = 5;
  ParamSet<double> ps;
  LayerNorm<double> ln(&ps, "ln", dim, GetParam());
  ps.finalize();
  Rng rng(5);
  // Non-trivial gamma and beta so their gradients and the activation's kink both matter.
  fillUniform(ps.value(), ps.size(), rng, -1.5, 1.5);
  std::vector<double> x(rows * dim), work(rows * dim), rstd(rows), y(rows * dim), r(rows * dim);
  fillUniform(x.data(), x.size(), rng, -2, 2);
  fillUniform(r.data(), r.size(), rng);
  auto loss = [&]() {
    work = x;
    ln.forward(work.data(), rstd.data(), rows, y.data());
    double s = 0;
    for (size_t i = 0; i < y.size(); ++i) s += y[i] * r[i];
    return s;
  };
  loss();
  std::vector<double> d = r;
  ps.zeroGrad();
  ln.backward(work.data(), rstd.data(), y.data(), d.data(), rows, true);
  EXPECT_GRADIENT_OK(checkGradient(ps.value(), ps.grad(), ps.size(), loss, 1000, rng),
                     "LayerNorm parameters");
  EXPECT_GRADIENT_OK(checkGradient(x.data(), d.data(), x.size(), loss, 1000, rng),
                     "LayerNorm input");
}

INSTANTIATE_TEST_SUITE_P(Activations, LayerNormGradient,
                         ::testing::Values(Activation::kNone, Activation::kReLU,
                                           Activation::kSigmoid));

class ActivationGradient : public ::testing::TestWithParam<Activation> {};

TEST_P(ActivationGradient, MatchesFiniteDifferences) {
  Rng rng(9);
  std::vector<double> x(50), y(50), r(50), dx(50);
  fillUniform(x.data(), x.size(), rng, -3, 3);
  fillUniform(r.data(), r.size(), rng);
  auto loss = [&]() {
    activationForward(GetParam(), x.data(), x.size(), y.data());
    double s = 0;
    for (size_t i = 0; i < y.size(); ++i) s += y[i] * r[i];
    return s;
  };
  loss();
  activationBackward(GetParam(), y.data(), r.data(), x.size(), dx.data());
  EXPECT_GRADIENT_OK(checkGradient(x.data(), dx.data(), x.size(), loss, 100, rng), "activation");
}

INSTANTIATE_TEST_SUITE_P(Activations, ActivationGradient,
                         ::testing::Values(Activation::kReLU, Activation::kSigmoid));

TEST(Activations, Values) {
  EXPECT_DOUBLE_EQ(activate(Activation::kReLU, -2.0), 0.0);
  EXPECT_DOUBLE_EQ(activate(Activation::kReLU, 3.0), 3.0);
  EXPECT_DOUBLE_EQ(activate(Activation::kSigmoid, 0.0), 0.5);
  EXPECT_NEAR(activate(Activation::kSigmoid, 2.0), 1 / (1 + std::exp(-2.0)), 1e-15);
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
