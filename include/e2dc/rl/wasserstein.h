// The 1-Wasserstein distance between two distributions of equal-weight atoms: R samples of weight
// 1/R against N quantile atoms of weight 1/N (a critic's quantiles at the midpoint fractions
// (i + 0.5)/N). Both quantile functions are steps, F^-1(u) = sorted value i on [i/n, (i+1)/n),
// so W1 = integral over u in [0, 1] of |F1^-1(u) - F2^-1(u)| is an exact sum over the merged
// breakpoints {i/R} and {j/N}, which are compared in integers.
#pragma once

#include <vector>

namespace e2dc {
namespace rl {

// W1 between the equal-weight atoms a (na values) and b (nb values), in any order. Returns NaN when
// either set is empty or holds a non-finite value.
double wasserstein1(const double* a, int na, const double* b, int nb);
inline double wasserstein1(const std::vector<double>& a, const std::vector<double>& b) {
  return wasserstein1(a.data(), static_cast<int>(a.size()), b.data(), static_cast<int>(b.size()));
}

// Mean and population standard deviation (divided by n) of n equal-weight atoms; NaN when n < 1.
double atomMean(const double* x, int n);
double atomStdDev(const double* x, int n);

}  // namespace rl
}  // namespace e2dc
