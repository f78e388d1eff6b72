#include "e2dc/nn/tau_embedding.h"

#include <algorithm>
#include <cmath>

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

template <class T>
void TauEmbedding<T>::cosineFeatures(const T* tau, int rows, int embedDim, T* cosines) {
  const double pi = 3.14159265358979323846;
  // cos((i+1)x) = 2 cos(x) cos(ix) - cos((i-1)x), in double: one libm call per row instead of
  // E, and the recurrence's error (~E * 1e-16) stays far below float resolution. Each row's
  // recurrence is a chain of dependent steps, so kBlock rows advance side by side (the compiler
  // vectorises across them); every row gets the same operations as alone.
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

template <class T>
void TauEmbedding<T>::forward(const T* tau, int rows, const Buffers& b) const {
  cosineFeatures(tau, rows, embed_, b.cosines);
  linear_.forward(b.cosines, rows, b.xhat);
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
