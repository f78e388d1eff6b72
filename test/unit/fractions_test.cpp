// Tests of the quantile fractions: fixed midpoints, and the IQN-style random partitions.
#include "e2dc/rl/fractions.h"

#include <gtest/gtest.h>

#include <vector>

namespace e2dc {
namespace rl {
namespace {

TEST(Fractions, FixAreMidpointsWithEqualWeights) {
  const int rows = 3, n = 4;
  std::vector<double> tau(rows * n, -1), w(rows * n, -1);
  Rng rng(1);
  const auto before = rng.state();
  sampleFractions(Fractions::kFixed, rows, n, rng, tau.data(), w.data());
  const double expected[4] = {0.125, 0.375, 0.625, 0.875};  // (i + 0.5) / 4
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < n; ++i) {
      EXPECT_DOUBLE_EQ(tau[r * n + i], expected[i]) << r << "," << i;
      EXPECT_DOUBLE_EQ(w[r * n + i], 0.25);
    }
  }
  // Fixed fractions draw nothing.
  EXPECT_TRUE(rng.state() == before);
}

TEST(Fractions, FixFloatOddCount) {
  const int n = 5;
  std::vector<float> tau(n), w(n);
  Rng rng(2);
  sampleFractions(Fractions::kFixed, 1, n, rng, tau.data(), w.data());
  const float expected[5] = {0.1f, 0.3f, 0.5f, 0.7f, 0.9f};
  for (int i = 0; i < n; ++i) {
    EXPECT_FLOAT_EQ(tau[i], expected[i]);
    EXPECT_FLOAT_EQ(w[i], 0.2f);
  }
}

// Bounds of p_i = (u_i + 0.1) / (sum_j u_j + 0.1 N), u ~ U[0, 1):
// p_i = x / (x + R) with x = u_i + 0.1 in [0.1, 1.1) and R = sum_{j != i} (u_j + 0.1) in
// [0.1 (N-1), 1.1 (N-1)). x / (x + R) grows with x and shrinks with R, so
//   p_i > 0.1 / (0.1 + 1.1 (N-1))   and   p_i < 1.1 / (1.1 + 0.1 (N-1)).
// (The looser 0.1 / (1.1 N) also holds.)
void checkIqnRow(const double* tau, const double* w, int n) {
  const double lo = 0.1 / (0.1 + 1.1 * (n - 1));
  const double hi = 1.1 / (1.1 + 0.1 * (n - 1));
  double sum = 0, cum = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_GT(w[i], 0.0);
    EXPECT_GE(w[i], lo * (1 - 1e-12)) << i;
    EXPECT_GE(w[i], 0.1 / (1.1 * n)) << i;
    EXPECT_LE(w[i], hi * (1 + 1e-12)) << i;
    // tau_hat_i = tau_{i-1} + p_i / 2, tau_{-1} = 0.
    EXPECT_NEAR(tau[i], cum + w[i] / 2, 1e-12) << i;
    cum += w[i];
    sum += w[i];
    EXPECT_GT(tau[i], 0.0);
    EXPECT_LT(tau[i], 1.0);
    if (i > 0) {
      EXPECT_GT(tau[i], tau[i - 1]) << i;
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(tau[0], w[0] / 2, 1e-15);
  EXPECT_NEAR(tau[n - 1], 1.0 - w[n - 1] / 2, 1e-12);
}

TEST(Fractions, IqnWeightsAndMidpoints) {
  const int rows = 50;
  for (int n : {1, 2, 8, 64}) {
    std::vector<double> tau(rows * n), w(rows * n);
    Rng rng(7 + n);
    sampleFractions(Fractions::kSampled, rows, n, rng, tau.data(), w.data());
    for (int r = 0; r < rows; ++r) checkIqnRow(&tau[r * n], &w[r * n], n);
  }
}

TEST(Fractions, IqnFloatWeightsSumToOne) {
  const int rows = 20, n = 32;
  std::vector<float> tau(rows * n), w(rows * n);
  Rng rng(3);
  sampleFractions(Fractions::kSampled, rows, n, rng, tau.data(), w.data());
  for (int r = 0; r < rows; ++r) {
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      EXPECT_GT(w[r * n + i], 0.1 / (1.1 * n) * 0.999);
      EXPECT_GT(tau[r * n + i], 0.f);
      EXPECT_LT(tau[r * n + i], 1.f);
      if (i > 0) {
        EXPECT_GT(tau[r * n + i], tau[r * n + i - 1]);
      }
      sum += w[r * n + i];
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
}

// The weights are (u + 0.1) normalised: rebuilding them from the same generator's uniforms
// (one per fraction, row by row) gives the same numbers.
TEST(Fractions, IqnWeightsAreNormalisedUniformsPlusOneTenth) {
  const int rows = 4, n = 5;
  std::vector<double> tau(rows * n), w(rows * n);
  Rng rng(11), replay(11);
  sampleFractions(Fractions::kSampled, rows, n, rng, tau.data(), w.data());
  for (int r = 0; r < rows; ++r) {
    double u[5], sum = 0;
    for (int i = 0; i < n; ++i) {
      u[i] = replay.uniform() + 0.1;
      sum += u[i];
    }
    for (int i = 0; i < n; ++i) EXPECT_NEAR(w[r * n + i], u[i] / sum, 1e-15) << r << "," << i;
  }
  // It drew exactly rows * n uniforms.
  EXPECT_TRUE(rng.state() == replay.state());
}

TEST(Fractions, IqnFreshPerRowAndSeeded) {
  const int rows = 6, n = 8;
  std::vector<double> a(rows * n), wa(rows * n), b(rows * n), wb(rows * n), c(rows * n),
      wc(rows * n);
  Rng r1(42), r2(42), r3(43);
  sampleFractions(Fractions::kSampled, rows, n, r1, a.data(), wa.data());
  sampleFractions(Fractions::kSampled, rows, n, r2, b.data(), wb.data());
  sampleFractions(Fractions::kSampled, rows, n, r3, c.data(), wc.data());
  EXPECT_EQ(a, b);
  EXPECT_EQ(wa, wb);
  EXPECT_NE(a, c);
  // Every pair of rows differs.
  for (int r = 0; r < rows; ++r) {
    for (int s = r + 1; s < rows; ++s) {
      bool differ = false;
      for (int i = 0; i < n; ++i) differ |= a[r * n + i] != a[s * n + i];
      EXPECT_TRUE(differ) << "rows " << r << " and " << s << " are equal";
    }
  }
  // A second call continues the stream: new fractions.
  sampleFractions(Fractions::kSampled, rows, n, r1, b.data(), wb.data());
  EXPECT_NE(a, b);
}

// Averaged over many rows, the weights are exchangeable: each fraction's mean weight is 1/N and the
// midpoints' means are (i + 0.5) / N.
TEST(Fractions, IqnMeanWeightIsUniform) {
  const int rows = 20000, n = 4;
  std::vector<double> tau(rows * n), w(rows * n);
  Rng rng(5);
  sampleFractions(Fractions::kSampled, rows, n, rng, tau.data(), w.data());
  for (int i = 0; i < n; ++i) {
    double mw = 0, mt = 0;
    for (int r = 0; r < rows; ++r) {
      mw += w[r * n + i];
      mt += tau[r * n + i];
    }
    EXPECT_NEAR(mw / rows, 0.25, 0.005) << i;
    EXPECT_NEAR(mt / rows, (i + 0.5) / n, 0.005) << i;
  }
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
