#include "e2dc/rl/wasserstein.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "e2dc/util/rng.h"

namespace e2dc {
namespace rl {
namespace {

TEST(Wasserstein1, TwoPointMasses) {
  EXPECT_DOUBLE_EQ(wasserstein1({3.0}, {7.0}), 4.0);
  EXPECT_DOUBLE_EQ(wasserstein1({7.0}, {3.0}), 4.0);
  EXPECT_DOUBLE_EQ(wasserstein1({2.0, 2.0, 2.0}, {-1.0}), 3.0);
}

TEST(Wasserstein1, ShiftedDistributionIsTheShift) {
  Rng rng(5);
  std::vector<double> a(37), b;
  for (auto& v : a) v = rng.normal() * 3.0;
  for (double v : a) b.push_back(v + 2.5);
  std::reverse(b.begin(), b.end());  // order must not matter
  EXPECT_NEAR(wasserstein1(a, b), 2.5, 1e-12);
  // Two copies of each atom are the same distribution as one copy.
  std::vector<double> twice(a);
  twice.insert(twice.end(), a.begin(), a.end());
  EXPECT_NEAR(wasserstein1(twice, a), 0.0, 1e-12);
  EXPECT_NEAR(wasserstein1(twice, b), 2.5, 1e-12);
}

// Hand-computed on the quantile functions:
//  {0, 1} (1/2 each) vs {0, 0.5, 1, 1.5} (1/4 each): |0-0|/4 + |0-0.5|/4 + |1-1|/4 + |1-1.5|/4.
//  {0, 1, 2} (1/3 each) vs {0, 2} (1/2 each): the overlaps [1/3, 1/2) and [1/2, 2/3) differ by 1.
TEST(Wasserstein1, UnequalCountsHandComputed) {
  EXPECT_NEAR(wasserstein1({0.0, 1.0}, {0.0, 0.5, 1.0, 1.5}), 0.25, 1e-15);
  EXPECT_NEAR(wasserstein1({0.0, 1.0, 2.0}, {0.0, 2.0}), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(wasserstein1({0.0, 2.0}, {2.0, 1.0, 0.0}), 1.0 / 3.0, 1e-15);
}

// R = 400 samples at (k + 0.5)/R (a uniform on [0, 1]) against the N = 4 midpoint quantiles
// (i + 0.5)/4: in each quarter the 100 samples lie symmetrically about its midpoint, at offsets
// (m + 0.5)/R, m = 0..49, on each side, so W1 = 4 * 2 * sum_m (m + 0.5)/R^2 = 4 * 2500/R^2 = 1/16.
TEST(Wasserstein1, SamplesAgainstMidpointQuantiles) {
  std::vector<double> samples, quantiles;
  for (int k = 0; k < 400; ++k) samples.push_back((k + 0.5) / 400);
  for (int i = 0; i < 4; ++i) quantiles.push_back((i + 0.5) / 4);
  EXPECT_NEAR(wasserstein1(samples, quantiles), 1.0 / 16.0, 1e-14);
}

// The other formula for W1 in one dimension: the integral of |F1(x) - F2(x)| dx over x.
TEST(Wasserstein1, MatchesTheCdfFormula) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int na = 1 + static_cast<int>(rng.below(30)), nb = 1 + static_cast<int>(rng.below(30));
    std::vector<double> a(na), b(nb), all;
    for (auto& v : a) v = rng.normal();
    for (auto& v : b) v = 0.5 + 2.0 * rng.uniform();
    if (trial % 4 == 0) b[0] = a[0];  // ties between the sets
    all = a;
    all.insert(all.end(), b.begin(), b.end());
    std::sort(all.begin(), all.end());
    auto cdf = [](const std::vector<double>& s, double x) {
      return static_cast<double>(
                 std::count_if(s.begin(), s.end(), [x](double v) { return v <= x; })) /
             s.size();
    };
    double expected = 0;
    for (size_t i = 0; i + 1 < all.size(); ++i)
      expected += std::fabs(cdf(a, all[i]) - cdf(b, all[i])) * (all[i + 1] - all[i]);
    EXPECT_NEAR(wasserstein1(a, b), expected, 1e-12) << "trial " << trial;
    EXPECT_NEAR(wasserstein1(a, b), wasserstein1(b, a), 1e-12);
  }
}

TEST(Wasserstein1, EmptyOrNonFiniteIsNaN) {
  EXPECT_TRUE(std::isnan(wasserstein1({}, {1.0})));
  EXPECT_TRUE(std::isnan(wasserstein1({1.0}, {})));
  EXPECT_TRUE(std::isnan(wasserstein1({1.0, NAN}, {1.0})));
  EXPECT_TRUE(std::isnan(wasserstein1({1.0}, {INFINITY})));
}

TEST(AtomStats, MeanAndPopulationStd) {
  const double x[] = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(atomMean(x, 4), 2.5);
  EXPECT_DOUBLE_EQ(atomStdDev(x, 4), std::sqrt(1.25));
  EXPECT_TRUE(std::isnan(atomMean(x, 0)));
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
