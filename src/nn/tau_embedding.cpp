#include "e2dc/nn/tau_embedding.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "e2dc/nn/matmul.h"

namespace e2dc {
namespace nn {

template <class T>
TauEmbedding<T>::TauEmbedding(ParamSet<T>* params, const std::string& name, int embedDim,
                              int hidden)
    : embed_(embedDim),
      linear_(params, name + ".linear", embedDim, hidden),
      norm_(params, name + ".norm", hidden, Activation::kSigmoid) {}

template <class T>
void TauEmbedding<T>::init(Rng& rng) {
  linear_.initDefault(rng);
  norm_.init();
}

namespace {

// cos(pi t) for t in [0, 1], as -sin(pi (t - 1/2)) by its Taylor series to the 15th power (the
// first term left out is below 1e-9).
inline float cosPiUnit(float t) {
  const float u = 3.14159265358979323846f * (t - 0.5f), u2 = u * u;
  float p = -1.0f / 1307674368000.0f;
  p = p * u2 + 1.0f / 6227020800.0f;
  p = p * u2 - 1.0f / 39916800.0f;
  p = p * u2 + 1.0f / 362880.0f;
  p = p * u2 - 1.0f / 5040.0f;
  p = p * u2 + 1.0f / 120.0f;
  p = p * u2 - 1.0f / 6.0f;
  p = p * u2 + 1.0f;
  return -p * u;
}

// cos(pi i t), i = 1..E, in double by the recurrence cos((i+1)x) = 2 cos(x) cos(ix) - cos((i-1)x):
// one libm call per row, and the recurrence's error (~E^2 * 1e-16) stays far below float
// resolution. Rows advance kBlock side by side (the compiler vectorises across them); every row
// gets the same operations as alone.
template <class T>
void recurrenceRows(const T* tau, int rows, int embedDim, T* cosines) {
  const double pi = 3.14159265358979323846;
  constexpr int kBlock = 16;
  const int blocks = (rows + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) if (rows >= 1024)
  for (int blk = 0; blk < blocks; ++blk) {
    const int r0 = blk * kBlock, n = std::min(kBlock, rows - r0);
    double c1[kBlock], prev[kBlock], cur[kBlock];
    for (int l = 0; l < kBlock; ++l) {
      c1[l] = l < n ? std::cos(pi * static_cast<double>(tau[r0 + l])) : 0.0;
      prev[l] = 1.0;
      cur[l] = c1[l];
    }
    T* c = cosines + static_cast<size_t>(r0) * embedDim;
    for (int i = 0; i < embedDim; ++i) {
      for (int l = 0; l < n; ++l) c[static_cast<size_t>(l) * embedDim + i] = static_cast<T>(cur[l]);
      for (int l = 0; l < kBlock; ++l) {
        const double next = 2.0 * c1[l] * cur[l] - prev[l];
        prev[l] = cur[l];
        cur[l] = next;
      }
    }
  }
}

// One row's float features from t0 = |tau| in [0, 1], each entry on its own, vectorised along the
// row. i * t0 is split exactly into p + e (FMA), p reduced mod 2 exactly, and cos(pi t) =
// cos(pi (2 - t)) folds the rest into [0, 1]: within 3e-7 of the exact cosine, the float rounding
// of the sum being the one error of note (a float product i * pi * t, as PyTorch forms it, is off
// by up to 1e-5 at i = 64). With kBf16, cb receives each feature's bf16 rounding as well.
template <bool kBf16>
void directRow(float t0, int embedDim, float* c, uint16_t* cb) {
  for (int i = 0; i < embedDim; ++i) {
    const float k = static_cast<float>(i + 1);
    const float p = k * t0;
    const float e = std::fma(k, t0, -p);
    float t = p - 2.0f * static_cast<float>(static_cast<int>(0.5f * p)) + e;
    t = std::min(t, 2.0f - t);
    const float v = cosPiUnit(t);
    c[i] = v;
    if constexpr (kBf16) cb[i] = toBfloat16(v);
  }
}

// The float features row by row; fractions outside [-1, 1] (or NaN) take the double recurrence.
void directRows(const float* tau, int rows, int embedDim, float* cosines, uint16_t* cosinesBf16) {
#pragma omp parallel for schedule(static) if (rows >= 1024)
  for (int r = 0; r < rows; ++r) {
    const size_t off = static_cast<size_t>(r) * embedDim;
    float* c = cosines + off;
    uint16_t* cb = cosinesBf16 ? cosinesBf16 + off : nullptr;
    const float t0 = std::fabs(tau[r]);
    if (!(t0 <= 1.0f)) {
      recurrenceRows(tau + r, 1, embedDim, c);
      if (cb)
        for (int i = 0; i < embedDim; ++i) cb[i] = toBfloat16(c[i]);
    } else if (cb) {
      directRow<true>(t0, embedDim, c, cb);
    } else {
      directRow<false>(t0, embedDim, c, nullptr);
    }
  }
}

}  // namespace

template <class T>
void TauEmbedding<T>::cosineFeatures(const T* tau, int rows, int embedDim, T* cosines,
                                     uint16_t* cosinesBf16) {
  if constexpr (std::is_same_v<T, float>) {
    directRows(tau, rows, embedDim, cosines, cosinesBf16);
  } else {
    if (cosinesBf16)
      throw std::invalid_argument("TauEmbedding::cosineFeatures: no bfloat16 features in double");
    recurrenceRows(tau, rows, embedDim, cosines);
  }
}

template <class T>
void TauEmbedding<T>::projectFeatures(const T* tau, int rows, T* cosines, T* x) {
  if (uint16_t* xb = linear_.bf16Input(rows)) {
    cosineFeatures(tau, rows, embed_, cosines, xb);
    linear_.forwardBf16(cosines, rows, x);
  } else {
    cosineFeatures(tau, rows, embed_, cosines);
    linear_.forward(cosines, rows, x);
  }
}

template <class T>
void TauEmbedding<T>::forward(const T* tau, int rows, const Buffers& b) {
  projectFeatures(tau, rows, b.cosines, b.xhat);
  norm_.forward(b.xhat, b.rstd, rows, b.out);
}

template <class T>
void TauEmbedding<T>::backward(const Buffers& b, T* dOut, int rows) {
  norm_.backward(b.xhat, b.rstd, b.out, dOut, rows, true);
  linear_.backward(b.cosines, dOut, rows, nullptr, true);
}

template class TauEmbedding<float>;
template class TauEmbedding<double>;

}  // namespace nn
}  // namespace e2dc
