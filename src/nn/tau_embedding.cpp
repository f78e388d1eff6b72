#include "e2dc/nn/tau_embedding.h"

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
#pragma omp parallel for schedule(static) if (rows >= 1024)
  for (int r = 0; r < rows; ++r) {
    // cos((i+1)x) = 2 cos(x) cos(ix) - cos((i-1)x), in double: one libm call per row instead of
    // E, and the recurrence's error (~E * 1e-16) stays far below float resolution.
    const double x = pi * static_cast<double>(tau[r]);
    const double c1 = std::cos(x);
    double prev = 1.0, cur = c1;
    T* c = cosines + static_cast<size_t>(r) * embedDim;
    for (int i = 0; i < embedDim; ++i) {
      c[i] = static_cast<T>(cur);
      const double next = 2.0 * c1 * cur - prev;
      prev = cur;
      cur = next;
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
