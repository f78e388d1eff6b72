// The float exp and sigmoid of the update's per-element kernels, as branch-free sequences of
// correctly rounded operations (std::fma, multiply, add, divide, integer bit operations on the
// float's pattern). A loop over them vectorises (GCC at -O3), and since every operation is spelled
// out (each multiply-add an explicit std::fma, none left for the compiler to contract), a value
// gets the same bits alone as inside a vectorised row. The double versions are the exact formulas
// on std::exp: the reference path.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace e2dc {
namespace nn {

namespace fast_math {

inline uint32_t bitsOf(float x) {
  uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}

inline float floatOf(uint32_t u) {
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}

// 2^k for k in [-126, 127], by its exponent bits.
inline float powerOfTwo(int32_t k) {
  return floatOf(static_cast<uint32_t>(k + 127) << 23);
}

}  // namespace fast_math

// exp(x) within 0.9 ulp (fast_math_test; a sweep of every float measured 0.894). Gradual
// underflow: results below FLT_MIN are subnormal and round to 0 from below -103.97; above
// ln(FLT_MAX) the result is inf; NaN stays NaN.
inline float fastExp(float x) {
  // Clamped where the result is 0 or inf already, which keeps n below in [-150, 128]; NaN fails
  // both comparisons and passes through.
  x = x < -104.0f ? -104.0f : x;
  x = x > 89.0f ? 89.0f : x;
  // n = round(x / ln 2): the sum with 1.5 * 2^23 rounds to an integer, held in t's low mantissa
  // bits.
  const float shifter = 12582912.0f;
  const float t = std::fma(x, 1.44269504088896341f, shifter);
  const float n = t - shifter;
  // r = x - n ln 2 with ln 2 in two parts (Cody and Waite); the first step is exact. |r| <= 0.347.
  float r = std::fma(n, -0.693359375f, x);
  r = std::fma(n, 2.12194440e-4f, r);
  // e^r = 1 + r + r^2 P(r), P the minimax polynomial of Cephes's expf, by Horner's rule.
  float p = 1.9875691500e-4f;
  p = std::fma(p, r, 1.3981999507e-3f);
  p = std::fma(p, r, 8.3334519073e-3f);
  p = std::fma(p, r, 4.1665795894e-2f);
  p = std::fma(p, r, 1.6666665459e-1f);
  p = std::fma(p, r, 5.0000001201e-1f);
  p = std::fma(p, r, 1.0f);
  p = std::fma(p, r, 1.0f);
  // 2^n as 2^a 2^b, a = floor(n / 2): both factors stay normal for n in [-150, 128], p 2^a is
  // exact, and the last product rounds once (to a subnormal where the result is one).
  const int32_t k = static_cast<int32_t>(fast_math::bitsOf(t) - fast_math::bitsOf(shifter));
  const int32_t a = k >> 1;
  return p * fast_math::powerOfTwo(a) * fast_math::powerOfTwo(k - a);
}

// 1 / (1 + exp(-x)) within 2.41 ulp (fast_math_test; a sweep of every float measured 2.402).
// With e = exp(-|x|) in (0, 1] nothing overflows; below 0 the sigmoid is e / (1 + e), so that
// small results keep their relative precision down into the subnormals. 0 below -103.97, 1 from
// 16.64 (where 1 + e rounds to 1); NaN stays NaN. A plain division: the compiled row has a dozen
// vector multiply-adds per division, so the division is not what bounds it, and a reciprocal
// estimate with a Newton step would cost accuracy and give other bits where the compiler does not
// vectorise (the estimate instructions differ from one instruction set to the next).
inline float fastSigmoid(float x) {
  const float e = fastExp(-std::fabs(x));
  const float num = x < 0.0f ? e : 1.0f;
  return num / (1.0f + e);
}

// The sigmoid of the update's kernels: fastSigmoid() in float, the exact formula in double.
inline float sigmoid(float x) {
  return fastSigmoid(x);
}
inline double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

// y[i] = sigmoid(x[i]) for i < n, vectorised in float, each entry the bits of sigmoid(x[i]);
// y may be x.
template <class T>
inline void sigmoid(const T* x, int n, T* y) {
  for (int i = 0; i < n; ++i) y[i] = sigmoid(x[i]);
}

}  // namespace nn
}  // namespace e2dc
