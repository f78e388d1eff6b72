// The one finite-difference helper every gradient test uses: central differences of a scalar loss
// with respect to sampled entries of a parameter (or input) buffer, compared with the analytic
// gradient by relative error. Run in double precision.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "e2dc/util/rng.h"

namespace e2dc {
namespace testing {

struct GradCheckResult {
  double maxRelError = 0;
  int checked = 0;
  int nonzero = 0;  // analytic entries of magnitude > 1e-8 (a gradient that is all zero is suspect)
};

// loss() must recompute the loss from x; grad holds the analytic gradient at the unperturbed x.
// Checks `samples` random indices (or all when n <= samples).
inline GradCheckResult checkGradient(double* x, const double* grad, size_t n,
                                     const std::function<double()>& loss, int samples, Rng& rng,
                                     double h = 1e-6) {
  GradCheckResult r;
  const bool all = n <= static_cast<size_t>(samples);
  const size_t count = all ? n : static_cast<size_t>(samples);
  for (size_t s = 0; s < count; ++s) {
    const size_t i = all ? s : static_cast<size_t>(rng.below(n));
    const double keep = x[i];
    x[i] = keep + h;
    const double up = loss();
    x[i] = keep - h;
    const double down = loss();
    x[i] = keep;
    const double numeric = (up - down) / (2 * h);
    const double analytic = grad[i];
    const double scale = std::max({std::fabs(numeric), std::fabs(analytic), 1e-7});
    r.maxRelError = std::max(r.maxRelError, std::fabs(numeric - analytic) / scale);
    ++r.checked;
    if (std::fabs(analytic) > 1e-8) ++r.nonzero;
  }
  return r;
}

inline void fillUniform(double* x, size_t n, Rng& rng, double lo = -1, double hi = 1) {
  for (size_t i = 0; i < n; ++i) x[i] = rng.uniform(lo, hi);
}

constexpr double kGradTolerance = 1e-4;

#define EXPECT_GRADIENT_OK(result, what)                                         \
  do {                                                                           \
    const auto& r_ = (result);                                                   \
    EXPECT_LT(r_.maxRelError, ::e2dc::testing::kGradTolerance) << (what);        \
    EXPECT_GT(r_.nonzero, r_.checked / 4) << (what) << ": gradient mostly zero"; \
  } while (0)

}  // namespace testing
}  // namespace e2dc
