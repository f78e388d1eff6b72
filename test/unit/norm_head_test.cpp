#include "e2dc/nn/norm_head.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "e2dc/nn/matmul.h"
#include "gradient_check.h"

namespace e2dc {
namespace nn {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

// A head and the same layers run one by one, over rows that fill groups and leave a tail.
struct Layers {
  explicit Layers(int dim)
      : norm(&ps, "norm", dim, Activation::kReLU), out(&ps, "out", dim, 1), head() {
    ps.finalize();
    head = NormHead<double>(&norm, &out);
  }
  ParamSet<double> ps;
  LayerNorm<double> norm;
  Linear<double> out;
  NormHead<double> head;
};

class NormHeadWidth : public ::testing::TestWithParam<int> {};

TEST_P(NormHeadWidth, MatchesTheLayersOneByOne) {
  const int dim = GetParam(), rows = 11;
  Layers l(dim);
  Rng rng(2);
  fillUniform(l.ps.value(), l.ps.size(), rng, -1.5, 1.5);
  std::vector<double> x(rows * dim);
  fillUniform(x.data(), x.size(), rng, -2, 2);
  std::vector<double> xa = x, rstdA(rows), y(rows * dim), zA(rows);
  l.norm.forward(xa.data(), rstdA.data(), rows, y.data());
  l.out.forward(y.data(), rows, zA.data());
  std::vector<double> xb = x, rstdB(rows), zB(rows);
  l.head.forward(xb.data(), rstdB.data(), rows, zB.data());
  for (int r = 0; r < rows; ++r) {
    EXPECT_NEAR(zA[r], zB[r], 1e-12) << "row " << r;
    EXPECT_NEAR(rstdA[r], rstdB[r], 1e-12) << "row " << r;
  }
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(xa[i], xb[i], 1e-12);
}

TEST_P(NormHeadWidth, MatchesFiniteDifferences) {
  const int dim = GetParam(), rows = 11;
  Layers l(dim);
  Rng rng(4);
  fillUniform(l.ps.value(), l.ps.size(), rng, -1.5, 1.5);
  std::vector<double> x(rows * dim), work(rows * dim), rstd(rows), z(rows), r(rows);
  fillUniform(x.data(), x.size(), rng, -2, 2);
  fillUniform(r.data(), r.size(), rng);
  auto loss = [&]() {
    work = x;
    l.head.forward(work.data(), rstd.data(), rows, z.data());
    double s = 0;
    for (int i = 0; i < rows; ++i) s += z[i] * r[i];
    return s;
  };
  loss();
  std::vector<double> dx(rows * dim), colsum(dim, 0.5);  // colsum is added to, not overwritten
  l.ps.zeroGrad();
  l.head.backward(work.data(), rstd.data(), r.data(), rows, true, dx.data(), nullptr,
                  colsum.data());
  // As in the norm's own test: at the default step the differences of a wide row are near the
  // loss's roundoff; at 1e-4 the truncation error is still far below the tolerance.
  const double h = dim > 16 ? 1e-4 : 1e-6;
  EXPECT_GRADIENT_OK(checkGradient(l.ps.value(), l.ps.grad(), l.ps.size(), loss, 400, rng, h),
                     "head parameters");
  EXPECT_GRADIENT_OK(checkGradient(x.data(), dx.data(), x.size(), loss, 400, rng, h), "head input");
  for (int k = 0; k < dim; ++k) {
    double s = 0.5;
    for (int i = 0; i < rows; ++i) s += dx[static_cast<size_t>(i) * dim + k];
    EXPECT_NEAR(colsum[k], s, 1e-12) << "column " << k;
  }
  // Without parameter gradients: the same input gradient, no parameter touched.
  loss();  // the checks left work at a perturbed point
  std::vector<double> dx2(rows * dim);
  l.ps.zeroGrad();
  l.head.backward(work.data(), rstd.data(), r.data(), rows, false, dx2.data(), nullptr, nullptr);
  EXPECT_EQ(dx, dx2);
  for (size_t i = 0; i < l.ps.size(); ++i) ASSERT_EQ(l.ps.grad()[i], 0.0) << "parameter " << i;
}

INSTANTIATE_TEST_SUITE_P(Widths, NormHeadWidth, ::testing::Values(6, 64, 256));

// The bf16 gradient is the f32 one rounded, and the sums are the same either way.
TEST(NormHead, Bfloat16GradientIsTheFloatOneRounded) {
  const int dim = 64, rows = 21;
  ParamSet<float> ps;
  LayerNorm<float> norm(&ps, "norm", dim, Activation::kReLU);
  Linear<float> out(&ps, "out", dim, 1);
  ps.finalize();
  NormHead<float> head(&norm, &out);
  Rng rng(6);
  for (size_t i = 0; i < ps.size(); ++i) ps.value()[i] = static_cast<float>(rng.uniform(-1, 1));
  std::vector<float> x(rows * dim), rstd(rows), z(rows), dz(rows);
  for (auto& v : x) v = static_cast<float>(rng.uniform(-2, 2));
  for (auto& v : dz) v = static_cast<float>(rng.uniform(-1, 1));
  head.forward(x.data(), rstd.data(), rows, z.data());
  std::vector<float> dx(rows * dim), sumA(dim, 0), sumB(dim, 0);
  std::vector<uint16_t> dxb(rows * dim);
  ps.zeroGrad();
  head.backward(x.data(), rstd.data(), dz.data(), rows, true, dx.data(), nullptr, sumA.data());
  const std::vector<float> gradA(ps.grad(), ps.grad() + ps.size());
  ps.zeroGrad();
  head.backward(x.data(), rstd.data(), dz.data(), rows, true, nullptr, dxb.data(), sumB.data());
  const std::vector<float> gradB(ps.grad(), ps.grad() + ps.size());
  for (size_t i = 0; i < dx.size(); ++i) ASSERT_EQ(dxb[i], toBfloat16(dx[i])) << "entry " << i;
  EXPECT_EQ(sumA, sumB);
  EXPECT_EQ(gradA, gradB);
}

TEST(NormHead, RefusesLayersThatAreNotAHead) {
  ParamSet<double> ps;
  LayerNorm<double> sigmoid(&ps, "a", 8, Activation::kSigmoid);
  LayerNorm<double> relu(&ps, "b", 8, Activation::kReLU);
  Linear<double> wide(&ps, "c", 8, 2);
  Linear<double> out(&ps, "d", 8, 1);
  ps.finalize();
  EXPECT_THROW(NormHead<double>(&sigmoid, &out), std::invalid_argument);
  EXPECT_THROW(NormHead<double>(&relu, &wide), std::invalid_argument);
  EXPECT_NO_THROW(NormHead<double>(&relu, &out));
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
