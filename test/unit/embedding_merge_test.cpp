#include "e2dc/nn/embedding_merge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "e2dc/nn/matmul.h"
#include "gradient_check.h"

namespace e2dc {
namespace nn {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

// Three base rows of 11 fractions each: rows that fill a group and leave a tail per base row.
constexpr int kBase = 3, kFrac = 11, kRows = kBase * kFrac;

// A merge on a norm with random parameters, random x (rows) and h (base rows).
struct MergeCase {
  MergeCase(int dim, uint64_t seed) : norm(&ps, "norm", dim, Activation::kSigmoid), rng(seed) {
    ps.finalize();
    merge = EmbeddingMerge<double>(&norm);
    fillUniform(ps.value(), ps.size(), rng, -1.5, 1.5);
    x.resize(kRows * dim);
    h.resize(kBase * dim);
    fillUniform(x.data(), x.size(), rng, -2, 2);
    fillUniform(h.data(), h.size(), rng, -1, 1);
  }
  ParamSet<double> ps;
  LayerNorm<double> norm;
  EmbeddingMerge<double> merge;
  Rng rng;
  std::vector<double> x, h;
};

class EmbeddingMergeWidth : public ::testing::TestWithParam<int> {};

TEST_P(EmbeddingMergeWidth, MatchesTheNormAndTheProductOneByOne) {
  const int dim = GetParam();
  MergeCase t(dim, 8);
  auto [norm, merge, x, h] = std::tie(t.norm, t.merge, t.x, t.h);
  std::vector<double> xa = x, rstdA(kRows), eA(kRows * dim);
  norm.forward(xa.data(), rstdA.data(), kRows, eA.data());
  std::vector<double> xb = x, rstdB(kRows), eB(kRows * dim), m(kRows * dim), m2(kRows * dim);
  merge.forward(xb.data(), rstdB.data(), kRows, 0, kFrac, h.data(), eB.data(), m.data(), nullptr);
  std::vector<double> xc = x, rstdC(kRows);
  merge.forward(xc.data(), rstdC.data(), kRows, 0, kFrac, h.data(), nullptr, m2.data(), nullptr);
  EXPECT_EQ(m, m2) << "the merge without the embedding kept";
  for (int r = 0; r < kRows; ++r)
    for (int k = 0; k < dim; ++k) {
      const size_t i = static_cast<size_t>(r) * dim + k;
      EXPECT_NEAR(eA[i], eB[i], 1e-12);
      EXPECT_NEAR(m[i], eA[i] * h[static_cast<size_t>(r / kFrac) * dim + k], 1e-12);
    }
}

TEST_P(EmbeddingMergeWidth, MatchesFiniteDifferences) {
  const int dim = GetParam();
  MergeCase t(dim, 10);
  auto [ps, merge, rng, x, h] = std::tie(t.ps, t.merge, t.rng, t.x, t.h);
  std::vector<double> r(kRows * dim);
  fillUniform(r.data(), r.size(), rng);
  std::vector<double> work(x.size()), rstd(kRows), e(x.size()), m(x.size());
  auto loss = [&]() {
    work = x;
    merge.forward(work.data(), rstd.data(), kRows, 0, kFrac, h.data(), e.data(), m.data(), nullptr);
    double s = 0;
    for (size_t i = 0; i < m.size(); ++i) s += m[i] * r[i];
    return s;
  };
  loss();
  std::vector<double> d = r, dh(kBase * dim), bias(dim, 0.5);  // bias is added to
  ps.zeroGrad();
  merge.backward(work.data(), rstd.data(), e.data(), false, d.data(), kRows, 0, kFrac, h.data(),
                 dh.data(), true, bias.data());
  const double step = dim > 16 ? 1e-4 : 1e-6;  // as in the norm's own test
  EXPECT_GRADIENT_OK(checkGradient(ps.value(), ps.grad(), ps.size(), loss, 400, rng, step),
                     "norm parameters");
  EXPECT_GRADIENT_OK(checkGradient(x.data(), d.data(), x.size(), loss, 400, rng, step), "x");
  EXPECT_GRADIENT_OK(checkGradient(h.data(), dh.data(), h.size(), loss, 400, rng, step), "h");
  for (int k = 0; k < dim; ++k) {
    double s = 0.5;
    for (int i = 0; i < kRows; ++i) s += d[static_cast<size_t>(i) * dim + k];
    EXPECT_NEAR(bias[k], s, 1e-12) << "column " << k;
  }
  // Without parameter gradients: the same dh, dm left as it was, no parameter touched.
  loss();
  std::vector<double> d2 = r, dh2(kBase * dim);
  ps.zeroGrad();
  merge.backward(work.data(), rstd.data(), e.data(), false, d2.data(), kRows, 0, kFrac, h.data(),
                 dh2.data(), false, nullptr);
  EXPECT_EQ(dh, dh2);
  EXPECT_EQ(d2, r);
  for (size_t i = 0; i < ps.size(); ++i) ASSERT_EQ(ps.grad()[i], 0.0) << "parameter " << i;
}

INSTANTIATE_TEST_SUITE_P(Widths, EmbeddingMergeWidth, ::testing::Values(6, 64, 256));

TEST(EmbeddingMerge, Bfloat16MergeIsTheFloatOneRounded) {
  const int dim = 64;
  ParamSet<float> ps;
  LayerNorm<float> norm(&ps, "norm", dim, Activation::kSigmoid);
  ps.finalize();
  EmbeddingMerge<float> merge(&norm);
  Rng rng(12);
  for (size_t i = 0; i < ps.size(); ++i) ps.value()[i] = static_cast<float>(rng.uniform(-1, 1));
  std::vector<float> x(kRows * dim), h(kBase * dim);
  for (auto& v : x) v = static_cast<float>(rng.uniform(-2, 2));
  for (auto& v : h) v = static_cast<float>(rng.uniform(-1, 1));
  std::vector<float> xa = x, xb = x, rstd(kRows), m(x.size());
  std::vector<uint16_t> mb(x.size());
  merge.forward(xa.data(), rstd.data(), kRows, 0, kFrac, h.data(), nullptr, m.data(), nullptr);
  merge.forward(xb.data(), rstd.data(), kRows, 0, kFrac, h.data(), nullptr, nullptr, mb.data());
  for (size_t i = 0; i < m.size(); ++i) ASSERT_EQ(mb[i], toBfloat16(m[i])) << "entry " << i;
}

TEST(EmbeddingMerge, RefusesWhatItCannotRun) {
  ParamSet<double> ps;
  LayerNorm<double> relu(&ps, "a", 8, Activation::kReLU);
  LayerNorm<double> sigmoid(&ps, "b", 8, Activation::kSigmoid);
  ps.finalize();
  EXPECT_THROW(EmbeddingMerge<double>{&relu}, std::invalid_argument);
  EmbeddingMerge<double> merge(&sigmoid);
  std::vector<double> buf(8 * 8), dh(8 * 8), bias(8);
  // A shared embedding has no parameter gradient here; rows must be whole base rows.
  EXPECT_THROW(merge.backward(buf.data(), buf.data(), buf.data(), true, buf.data(), 4, 0, 4,
                              buf.data(), dh.data(), true, bias.data()),
               std::logic_error);
  EXPECT_THROW(merge.backward(buf.data(), buf.data(), buf.data(), false, buf.data(), 6, 0, 4,
                              buf.data(), dh.data(), true, bias.data()),
               std::invalid_argument);
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
