#include "e2dc/nn/fast_math.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace e2dc {
namespace nn {
namespace {

// The float error bounds, in units of the float spacing at the exact value (2^-149 among the
// subnormals): a sweep of all 2^32 floats measured 0.894 ulp for exp (at 26.69) and 2.402 ulp for
// the sigmoid (at -4.157).
constexpr double kExpUlps = 0.9;
constexpr double kSigmoidUlps = 2.41;

double exactExp(float x) {
  return std::exp(static_cast<double>(x));
}
double exactSigmoid(float x) {
  return 1.0 / (1.0 + std::exp(-static_cast<double>(x)));
}

// The spacing of floats at |v| (a float's ulp there), 2^-149 below FLT_MIN.
double floatSpacing(double v) {
  v = std::fabs(v);
  if (v < FLT_MIN) return std::ldexp(1.0, -149);
  int e;
  std::frexp(v, &e);
  return std::ldexp(1.0, e - 24);
}

// The functions called one value at a time: through a volatile pointer, so that the compiler
// cannot vectorise the calls.
float (*volatile scalarExp)(float) = fastExp;
float (*volatile scalarSigmoid)(float) = fastSigmoid;

struct Worst {
  double ulps = 0;
  float at = 0;
  void add(float x, float got, double exact) {
    const double u = std::fabs(got - exact) / floatSpacing(exact);
    if (u > ulps || std::isnan(u)) ulps = u, at = x;
  }
};

// Checks the inputs in xs: each against the exact value, the row function's bits against the
// scalar's.
void sweep(const std::vector<float>& xs, Worst* wExp, Worst* wSig, int* mismatches) {
  std::vector<float> sig(xs.size()), ex(xs.size());
  sigmoid(xs.data(), static_cast<int>(xs.size()), sig.data());
  for (size_t i = 0; i < xs.size(); ++i) ex[i] = fastExp(xs[i]);  // a loop the compiler vectorises
  for (size_t i = 0; i < xs.size(); ++i) {
    const float x = xs[i];
    const float s = scalarSigmoid(x), e = scalarExp(x);
    const bool sameBits = fast_math::bitsOf(s) == fast_math::bitsOf(sig[i]) &&
                          fast_math::bitsOf(e) == fast_math::bitsOf(ex[i]);
    if (!sameBits && (*mismatches)++ < 5)
      ADD_FAILURE() << "row and scalar differ at " << x << ": sigmoid " << sig[i] << " vs " << s
                    << ", exp " << ex[i] << " vs " << e;
    if (std::isnan(x)) continue;
    wSig->add(x, s, exactSigmoid(x));
    // Beyond FLT_MAX the float result is inf, which the edge tests check.
    if (exactExp(x) <= FLT_MAX) wExp->add(x, e, exactExp(x));
  }
}

// Every 509th bit pattern of the whole float range (NaNs included), and every 13th float with
// 1/8 <= |x| <= 128, where both functions vary the most.
TEST(FastMath, ExpAndSigmoidAreWithinTheirBoundsOverTheFloatRange) {
  Worst wExp, wSig;
  int mismatches = 0;
  std::vector<float> xs;
  xs.reserve(1 << 20);
  auto flush = [&]() {
    sweep(xs, &wExp, &wSig, &mismatches);
    xs.clear();
  };
  for (uint64_t u = 0; u < (uint64_t(1) << 32); u += 509) {
    xs.push_back(fast_math::floatOf(static_cast<uint32_t>(u)));
    if (xs.size() == xs.capacity()) flush();
  }
  const uint32_t lo = fast_math::bitsOf(0.125f), hi = fast_math::bitsOf(128.0f);
  for (uint32_t sign : {0u, 0x80000000u})
    for (uint32_t u = lo; u <= hi; u += 13) {
      xs.push_back(fast_math::floatOf(sign | u));
      if (xs.size() == xs.capacity()) flush();
    }
  flush();
  EXPECT_EQ(mismatches, 0);
  EXPECT_LE(wExp.ulps, kExpUlps) << "exp at " << wExp.at;
  EXPECT_LE(wSig.ulps, kSigmoidUlps) << "sigmoid at " << wSig.at;
  // The bounds are tight: the sweep finds errors near them.
  EXPECT_GT(wExp.ulps, 0.7);
  EXPECT_GT(wSig.ulps, 1.5);
}

TEST(FastMath, EdgesAreExact) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(fastExp(0.0f), 1.0f);
  EXPECT_EQ(fastExp(-0.0f), 1.0f);
  EXPECT_EQ(fastExp(inf), inf);
  EXPECT_EQ(fastExp(-inf), 0.0f);
  EXPECT_TRUE(std::isnan(fastExp(nan)));
  EXPECT_TRUE(std::isnan(fastExp(-nan)));
  EXPECT_EQ(fastExp(FLT_MAX), inf);
  EXPECT_EQ(fastExp(-FLT_MAX), 0.0f);
  EXPECT_EQ(fastExp(FLT_MIN), 1.0f);
  EXPECT_EQ(fastSigmoid(0.0f), 0.5f);
  EXPECT_EQ(fastSigmoid(-0.0f), 0.5f);
  EXPECT_EQ(fastSigmoid(inf), 1.0f);
  EXPECT_EQ(fastSigmoid(-inf), 0.0f);
  EXPECT_EQ(fastSigmoid(FLT_MAX), 1.0f);
  EXPECT_EQ(fastSigmoid(-FLT_MAX), 0.0f);
  EXPECT_TRUE(std::isnan(fastSigmoid(nan)));
  EXPECT_TRUE(std::isnan(fastSigmoid(-nan)));
  EXPECT_EQ(sigmoid(0.0), 0.5);
  EXPECT_EQ(sigmoid(3.0), 1.0 / (1.0 + std::exp(-3.0)));
}

// Around each threshold, every float: exp is inf exactly where the float exp overflows and 0
// exactly where it rounds to 0; the sigmoid is 1 wherever the exact value rounds to 1, 0 exactly
// where it rounds to 0, and never flushes a subnormal result to 0.
TEST(FastMath, SaturatesWhereTheExactFunctionDoes) {
  auto around = [](float x, int n, auto check) {
    const uint32_t u = fast_math::bitsOf(x);
    for (uint32_t v = u - n; v <= u + n; ++v) check(fast_math::floatOf(v));
  };
  around(std::log(FLT_MAX), 2000, [](float x) {
    EXPECT_EQ(std::isinf(fastExp(x)), std::isinf(static_cast<float>(exactExp(x)))) << x;
  });
  for (float x : {-103.97f, -87.3365f})
    around(x, 2000, [](float x) {
      const float exact = static_cast<float>(exactExp(x));
      EXPECT_EQ(fastExp(x) == 0.0f, exact == 0.0f) << x;
      EXPECT_LE(std::fabs(fastExp(x) - exactExp(x)), kExpUlps * floatSpacing(exactExp(x))) << x;
    });
  for (float x : {-103.97f, -87.3365f})
    around(x, 2000, [](float x) {
      EXPECT_EQ(fastSigmoid(x) == 0.0f, static_cast<float>(exactSigmoid(x)) == 0.0f) << x;
    });
  around(17.33f, 20000, [](float x) {
    if (static_cast<float>(exactSigmoid(x)) == 1.0f) EXPECT_EQ(fastSigmoid(x), 1.0f) << x;
  });
  // A subnormal result: e^-100 is about 3.7e-44.
  EXPECT_GT(fastSigmoid(-100.0f), 0.0f);
  EXPECT_LT(fastSigmoid(-100.0f), FLT_MIN);
  EXPECT_GT(fastExp(-100.0f), 0.0f);
}

}  // namespace
}  // namespace nn
}  // namespace e2dc
