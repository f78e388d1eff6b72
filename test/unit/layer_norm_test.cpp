#include "e2dc/nn/layer_norm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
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

// Width 6 runs the kernels for any width; 64 and 256 those of a compile-time width. Eleven rows
// fill a row group and leave a tail.
class LayerNormGradient : public ::testing::TestWithParam<std::tuple<int, Activation>> {};

TEST_P(LayerNormGradient, MatchesFiniteDifferences) {
  const int dim = std::get<0>(GetParam()), rows = 11;
  ParamSet<double> ps;
  LayerNorm<double> ln(&ps, "ln", dim, std::get<1>(GetParam()));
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
  // A wide row's input gradients are small (about 1/sqrt(width)), near the roundoff of the loss's
  // differences at the default step; at h = 1e-4 the central difference's truncation error is
  // still far below the tolerance.
  const double h = dim > 16 ? 1e-4 : 1e-6;
  EXPECT_GRADIENT_OK(checkGradient(ps.value(), ps.grad(), ps.size(), loss, 400, rng, h),
                     "LayerNorm parameters");
  EXPECT_GRADIENT_OK(checkGradient(x.data(), d.data(), x.size(), loss, 400, rng, h),
                     "LayerNorm input");
}

INSTANTIATE_TEST_SUITE_P(WidthsAndActivations, LayerNormGradient,
                         ::testing::Combine(::testing::Values(6, 64, 256),
                                            ::testing::Values(Activation::kNone, Activation::kReLU,
                                                              Activation::kSigmoid)));

// Rows run in groups; each must get the bits it gets alone (one row per call), in forward and
// backward. The parameter gradients sum the same terms in the same order, but the compiler may
// fuse a row's multiply into the running sum (FMA), which a sum that starts from zero lacks: those
// agree to rounding.
TEST(LayerNorm, GroupedRowsMatchRowsAlone) {
  const int dim = 64, rows = 19;
  for (Activation act : {Activation::kReLU, Activation::kSigmoid}) {
    ParamSet<float> ps;
    LayerNorm<float> ln(&ps, "ln", dim, act);
    ps.finalize();
    Rng rng(3);
    std::vector<float> p(ps.size());
    for (auto& v : p) v = static_cast<float>(rng.uniform(-1.5, 1.5));
    std::copy(p.begin(), p.end(), ps.value());
    std::vector<float> x(rows * dim), r(rows * dim);
    for (auto& v : x) v = static_cast<float>(rng.uniform(-2, 2));
    for (auto& v : r) v = static_cast<float>(rng.uniform(-1, 1));

    std::vector<float> xa = x, ra = r, rstdA(rows), yA(rows * dim);
    ps.zeroGrad();
    ln.forward(xa.data(), rstdA.data(), rows, yA.data());
    ln.backward(xa.data(), rstdA.data(), yA.data(), ra.data(), rows, true);
    const std::vector<float> gradA(ps.grad(), ps.grad() + ps.size());

    std::vector<float> xb = x, rb = r, rstdB(rows), yB(rows * dim);
    ps.zeroGrad();
    for (int i = 0; i < rows; ++i) {
      const size_t o = static_cast<size_t>(i) * dim;
      ln.forward(xb.data() + o, rstdB.data() + i, 1, yB.data() + o);
      ln.backward(xb.data() + o, rstdB.data() + i, yB.data() + o, rb.data() + o, 1, true);
    }
    const std::vector<float> gradB(ps.grad(), ps.grad() + ps.size());
    EXPECT_EQ(yA, yB);
    EXPECT_EQ(rstdA, rstdB);
    EXPECT_EQ(xa, xb);
    EXPECT_EQ(ra, rb);
    for (size_t i = 0; i < gradA.size(); ++i)
      EXPECT_NEAR(gradA[i], gradB[i], 1e-5f * (1 + std::fabs(gradA[i]))) << "parameter " << i;
  }
}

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
