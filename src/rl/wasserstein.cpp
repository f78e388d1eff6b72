#include "e2dc/rl/wasserstein.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace e2dc {
namespace rl {

double wasserstein1(const double* a, int na, const double* b, int nb) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (na < 1 || nb < 1) return nan;
  std::vector<double> x(a, a + na), y(b, b + nb);
  for (double v : x)
    if (!std::isfinite(v)) return nan;
  for (double v : y)
    if (!std::isfinite(v)) return nan;
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  // On the common grid u = k / (na * nb): x's atom i covers k in [i*nb, (i+1)*nb), y's atom j
  // covers [j*na, (j+1)*na). Walk both and add |x_i - y_j| times each overlap.
  const int64_t A = na, B = nb;
  int64_t i = 0, j = 0, at = 0;
  double sum = 0;
  while (i < A && j < B) {
    const int64_t endX = (i + 1) * B, endY = (j + 1) * A;
    const int64_t end = std::min(endX, endY);
    sum += std::fabs(x[i] - y[j]) * static_cast<double>(end - at);
    at = end;
    if (endX == end) ++i;
    if (endY == end) ++j;
  }
  return sum / (static_cast<double>(A) * static_cast<double>(B));
}

double atomMean(const double* x, int n) {
  if (n < 1) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (int i = 0; i < n; ++i) s += x[i];
  return s / n;
}

double atomStdDev(const double* x, int n) {
  if (n < 1) return std::numeric_limits<double>::quiet_NaN();
  const double m = atomMean(x, n);
  double s = 0;
  for (int i = 0; i < n; ++i) s += (x[i] - m) * (x[i] - m);
  return std::sqrt(s / n);
}

}  // namespace rl
}  // namespace e2dc
