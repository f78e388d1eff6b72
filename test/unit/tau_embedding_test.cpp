#include "e2dc/nn/tau_embedding.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "e2dc/nn/matmul.h"
#include "gradient_check.h"

namespace e2dc {
namespace nn {
namespace {

using e2dc::testing::checkGradient;
using e2dc::testing::fillUniform;

TEST(TauEmbedding, CosineFeaturesStartAtOne) {
  const double tau[] = {0.25};
  double c[3];
  TauEmbedding<double>::cosineFeatures(tau, 1, 3, c);
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(c[0], std::cos(pi * 1 * 0.25), 1e-15);
  EXPECT_NEAR(c[1], std::cos(pi * 2 * 0.25), 1e-15);
  EXPECT_NEAR(c[2], std::cos(pi * 3 * 0.25), 1e-15);
}

// The float features, computed entry by entry, against the exact cosine: fractions across [0, 1]
// with its ends and neighbours, and outside it (negative, above 1, which take another path).
TEST(TauEmbedding, FloatCosineFeaturesAreWithinRounding) {
  const int E = 64;
  std::vector<float> tau = {0.0f,  1.0f,     0.5f,  1e-7f, 0.999999f,
                            0.25f, 1.0f / 3, -0.3f, 1.7f,  -1.0f};
  Rng rng(4);
  for (int i = 0; i < 2000; ++i) tau.push_back(static_cast<float>(rng.uniform()));
  const int rows = static_cast<int>(tau.size());
  std::vector<float> c(static_cast<size_t>(rows) * E);
  TauEmbedding<float>::cosineFeatures(tau.data(), rows, E, c.data());
  const double pi = 3.14159265358979323846;
  double worst = 0;
  for (int r = 0; r < rows; ++r)
    for (int i = 0; i < E; ++i) {
      const double exact = std::cos(pi * (i + 1) * static_cast<double>(tau[r]));
      worst = std::max(worst, std::fabs(c[static_cast<size_t>(r) * E + i] - exact));
    }
  EXPECT_LT(worst, 3e-7);
  EXPECT_EQ(c[0], 1.0f) << "cos(0)";
  EXPECT_EQ(c[static_cast<size_t>(1) * E], -1.0f) << "cos(pi)";
}

// The bf16 features are each float feature's toBfloat16(), the float features unchanged by
// writing them, for fractions in [0, 1] and outside it (the other path).
TEST(TauEmbedding, Bfloat16FeaturesAreTheFloatOnesRounded) {
  const int E = 64;
  std::vector<float> tau = {0.0f, 1.0f, 0.5f, -0.3f, 1.7f, -1.0f};
  Rng rng(6);
  for (int i = 0; i < 200; ++i) tau.push_back(static_cast<float>(rng.uniform()));
  const int rows = static_cast<int>(tau.size());
  std::vector<float> c(static_cast<size_t>(rows) * E), c2(c.size());
  std::vector<uint16_t> cb(c.size());
  TauEmbedding<float>::cosineFeatures(tau.data(), rows, E, c.data());
  TauEmbedding<float>::cosineFeatures(tau.data(), rows, E, c2.data(), cb.data());
  EXPECT_EQ(c, c2);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_EQ(cb[i], toBfloat16(c[i])) << "entry " << i;
  double d[4];
  const double t[] = {0.5};
  EXPECT_THROW(TauEmbedding<double>::cosineFeatures(t, 1, 4, d, cb.data()), std::invalid_argument);
}

// In bfloat16 the product's operand comes from the features' pass: the same bits as the product
// that converts the float features itself.
TEST(TauEmbedding, Bfloat16ForwardMatchesTheProductOnTheFloatFeatures) {
  const int E = 16, H = 32, rows = 40;
  ParamSet<float> ps;
  TauEmbedding<float> emb(&ps, "tau", E, H);
  ps.finalize();
  ps.setPrecision(Precision::kBfloat16);
  Rng rng(7);
  emb.init(rng);
  std::vector<float> tau(rows);
  for (auto& t : tau) t = static_cast<float>(rng.uniform());
  std::vector<float> cos(rows * E), xhat(rows * H), rstd(rows), out(rows * H);
  typename TauEmbedding<float>::Buffers b{cos.data(), xhat.data(), rstd.data(), out.data()};
  emb.forward(tau.data(), rows, b);
  ASSERT_NE(emb.linear().bf16Input(rows), nullptr) << "the product runs in bfloat16";
  std::vector<float> cos2(rows * E), x2(rows * H), rstd2(rows), out2(rows * H);
  TauEmbedding<float>::cosineFeatures(tau.data(), rows, E, cos2.data());
  emb.linear().forward(cos2.data(), rows, x2.data());
  emb.norm().forward(x2.data(), rstd2.data(), rows, out2.data());
  EXPECT_EQ(cos, cos2);
  EXPECT_EQ(xhat, x2);
  EXPECT_EQ(out, out2);
}

TEST(TauEmbedding, ParameterGradientsMatchFiniteDifferences) {
  const int E = 8, H = 6, rows = 9;
  ParamSet<double> ps;
  TauEmbedding<double> emb(&ps, "tau", E, H);
  ps.finalize();
  Rng rng(21);
  emb.init(rng);
  // Perturb the LayerNorm away from gamma=1, beta=0 so its gradients are exercised too.
  for (size_t i = 0; i < ps.size(); ++i) ps.value()[i] += rng.uniform(-0.3, 0.3);
  std::vector<double> tau(rows), cosines(rows * E), xhat(rows * H), rstd(rows), out(rows * H),
      r(rows * H);
  for (auto& t : tau) t = rng.uniform();
  fillUniform(r.data(), r.size(), rng);
  typename TauEmbedding<double>::Buffers b{cosines.data(), xhat.data(), rstd.data(), out.data()};
  auto loss = [&]() {
    emb.forward(tau.data(), rows, b);
    double s = 0;
    for (size_t i = 0; i < out.size(); ++i) s += out[i] * r[i];
    return s;
  };
  loss();
  std::vector<double> d = r;
  ps.zeroGrad();
  emb.backward(b, d.data(), rows);
  EXPECT_GRADIENT_OK(checkGradient(ps.value(), ps.grad(), ps.size(), loss, 1000, rng),
                     "tau embedding parameters");
  for (double v : out) {
    EXPECT_GT(v, 0.0);
    EXPECT_LT(v, 1.0);
  }
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
