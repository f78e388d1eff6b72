#include "e2dc/nn/tau_embedding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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
