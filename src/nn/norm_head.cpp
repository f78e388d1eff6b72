#include "e2dc/nn/norm_head.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "e2dc/nn/matmul.h"
#include "row_kernels.h"

namespace e2dc {
namespace nn {

namespace {

using rows::ConstRow;
using rows::kGroup;
using rows::Row;
using rows::withWidth;

// Per-thread sums: dgamma, dbeta, dW of the output layer and colsum(dx), H each, then the output
// bias; the stride keeps every thread's block on its own cache lines.
size_t partialStride(int n) {
  return rows::perThreadStride(static_cast<size_t>(4 * n + 1));
}

template <int N, int G, class T>
E2DC_FLATTEN void forwardGroup(T* x, T* rstd, int r0, int n, const T* g, const T* b, const T* w,
                               T bOut, T eps, T* z) {
  ConstRow<T, N> gamma(g, n), beta(b, n), wOut(w, n);
  rows::normaliseGroup<N, G>(x, rstd, r0, n, eps, [&](int r, const Row<T, N>& xr) {
    z[r] = ((gamma * xr + beta).max(T(0)) * wOut).sum() + bOut;
  });
}

// The backward of G rows from r0, their gradients of x built in work (G rows of n) and, when
// dxBf16 is not null, copied from there in bf16.
template <int N, int G, class T>
E2DC_FLATTEN void backwardGroup(const T* xhat, const T* rstd, const T* dz, int r0, int n,
                                const T* g, const T* b, const T* w, T* work, uint16_t* dxBf16,
                                T* part, bool paramGrad, bool sumPrev) {
  ConstRow<T, N> gamma(g, n), beta(b, n), wOut(w, n);
  Row<T, N> dw(part + 2 * n, n), dsum(part + 3 * n, n);
  T& dbOut = part[4 * n];
  rows::normBackwardGroup<N, G>(
      xhat, rstd, r0, n, g, paramGrad ? part : nullptr, part + n,
      [&](int j) { return work + static_cast<size_t>(j) * n; },
      [&](int r, Row<T, N>& d, const ConstRow<T, N>& xr) {
        const T dzr = dz[r];
        const auto pre = gamma * xr + beta;
        if (paramGrad) {
          dw += dzr * pre.max(T(0));
          dbOut += dzr;
        }
        d = (pre > T(0)).select(dzr * wOut, T(0));  // through the ReLU
      },
      [&](int r, const Row<T, N>& d) {
        if (sumPrev) dsum += d;
        if constexpr (std::is_same_v<T, float>) {
          if (dxBf16) {
            uint16_t* o = dxBf16 + static_cast<size_t>(r) * n;
            const T* v = d.data();
            for (int k = 0; k < n; ++k) o[k] = toBfloat16(v[k]);
          }
        }
      });
}

}  // namespace

template <class T>
NormHead<T>::NormHead(LayerNorm<T>* norm, Linear<T>* out)
    : norm_(norm), out_(out), dim_(norm->dim()) {
  if (norm->activation() != Activation::kReLU || out->in() != dim_ || out->out() != 1)
    throw std::invalid_argument("NormHead: needs a ReLU LayerNorm of width " +
                                std::to_string(dim_) + " and a Linear from it to 1, got " +
                                std::to_string(out->in()) + " -> " + std::to_string(out->out()));
  maxThreads_ = std::max(omp_get_num_procs(), omp_get_max_threads());
  partial_.assign(static_cast<size_t>(maxThreads_) * partialStride(dim_), T(0));
  scratch_.assign(static_cast<size_t>(maxThreads_) * kGroup * dim_, T(0));
}

template <class T>
void NormHead<T>::forward(T* x, T* rstd, int rows, T* z) const {
  const int n = dim_;
  const T* g = norm_->gamma();
  const T* b = norm_->beta();
  const T* w = out_->weight();
  const T bOut = out_->bias()[0];
  const T eps = static_cast<T>(norm_->eps());
  withWidth(n, [&](auto width) {
    constexpr int N = decltype(width)::value;
    const int groups = rows / kGroup;
#pragma omp parallel for schedule(static) if (rows >= rows::kParallelRows)
    for (int q = 0; q < groups; ++q)
      forwardGroup<N, kGroup>(x, rstd, q * kGroup, n, g, b, w, bOut, eps, z);
    for (int r = groups * kGroup; r < rows; ++r)
      forwardGroup<N, 1>(x, rstd, r, n, g, b, w, bOut, eps, z);
  });
}

template <class T>
void NormHead<T>::backward(const T* xhat, const T* rstd, const T* dz, int rows, bool paramGrad,
                           T* dx, uint16_t* dxBf16, T* prevBias) {
  if (!dx && (!dxBf16 || !std::is_same_v<T, float>))
    throw std::invalid_argument("NormHead::backward: no buffer for the gradient of x");
  const int n = dim_;
  const T* g = norm_->gamma();
  const T* b = norm_->beta();
  const T* w = out_->weight();
  const size_t stride = partialStride(n);
  const int nThreads = rows::teamSize(rows, maxThreads_);
  const bool sumPrev = prevBias != nullptr;
  T* partial = partial_.data();
  std::fill(partial, partial + nThreads * stride, T(0));
  T* scratch = scratch_.data();
  uint16_t* bf16 = dx ? nullptr : dxBf16;
  // A group's gradient rows: in dx itself, else in the thread's scratch rows.
  auto work = [&](int t, int r0) {
    return dx ? dx + static_cast<size_t>(r0) * n : scratch + static_cast<size_t>(t) * kGroup * n;
  };
  withWidth(n, [&](auto width) {
    constexpr int N = decltype(width)::value;
    const int groups = rows / kGroup;
#pragma omp parallel num_threads(nThreads)
    {
      const int t = omp_get_thread_num();
#pragma omp for schedule(static)
      for (int q = 0; q < groups; ++q)
        backwardGroup<N, kGroup>(xhat, rstd, dz, q * kGroup, n, g, b, w, work(t, q * kGroup), bf16,
                                 partial + t * stride, paramGrad, sumPrev);
    }
    // The last rows into the first thread's sums, after its own: a fixed order.
    for (int r = groups * kGroup; r < rows; ++r)
      backwardGroup<N, 1>(xhat, rstd, dz, r, n, g, b, w, work(0, r), bf16, partial, paramGrad,
                          sumPrev);
  });
  if (!paramGrad && !sumPrev) return;
  T* dgamma = norm_->gammaGrad();
  T* dbeta = norm_->betaGrad();
  T* dw = out_->weightGrad();
  for (int t = 0; t < nThreads; ++t) {
    const T* p = partial + t * stride;
    if (paramGrad) {
      for (int i = 0; i < n; ++i) dgamma[i] += p[i], dbeta[i] += p[n + i], dw[i] += p[2 * n + i];
      out_->biasGrad()[0] += p[4 * n];
    }
    if (sumPrev)
      for (int i = 0; i < n; ++i) prevBias[i] += p[3 * n + i];
  }
}

template class NormHead<float>;
template class NormHead<double>;

}  // namespace nn
}  // namespace e2dc
