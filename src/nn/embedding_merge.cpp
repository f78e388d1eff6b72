#include "e2dc/nn/embedding_merge.h"

#include <omp.h>

#include <algorithm>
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

size_t partialStride(int n) {
  return rows::perThreadStride(static_cast<size_t>(3 * n));
}

// G rows from i (storage rows; pass row r0 + i): e rows go to eOut (G rows of n).
template <int N, int G, class T>
E2DC_FLATTEN void forwardGroup(T* x, T* rstd, int i0, int n, const T* g, const T* b, T eps, int r0,
                               int nFrac, const T* h, T* eOut, bool eKept, T* m, uint16_t* mBf16) {
  ConstRow<T, N> gamma(g, n), beta(b, n);
  rows::normaliseGroup<N, G>(x, rstd, i0, n, eps, [&](int i, const Row<T, N>& xr) {
    Row<T, N> e(eOut + static_cast<size_t>(eKept ? i : i - i0) * n, n);
    e = T(1) / (T(1) + (-(gamma * xr + beta)).exp());
    ConstRow<T, N> hb(h + static_cast<size_t>((r0 + i) / nFrac) * n, n);
    if (m) {
      Row<T, N>(m + static_cast<size_t>(i) * n, n) = e * hb;
    } else if constexpr (std::is_same_v<T, float>) {
      uint16_t* o = mBf16 + static_cast<size_t>(i) * n;
      const T* ev = e.data();
      const T* hv = hb.data();
      for (int k = 0; k < n; ++k) o[k] = toBfloat16(ev[k] * hv[k]);
    }
  });
}

// G rows from i0 of one base row (h row hb, dh row dhb).
template <int N, int G, class T>
E2DC_FLATTEN void backwardGroup(const T* xhat, const T* rstd, const T* e, bool sharedE, T* dm,
                                int i0, int f0, int n, const T* g, const T* hbp, T* dhbp, T* part,
                                bool paramGrad, bool sumPrev) {
  ConstRow<T, N> hb(hbp, n);
  Row<T, N> dhb(dhbp, n), dsum(part + 2 * n, n);
  auto eRow = [&](int j) {
    return ConstRow<T, N>(
        e + (sharedE ? static_cast<size_t>(f0 + j) : static_cast<size_t>(i0 + j)) * n, n);
  };
  if (!paramGrad) {
    for (int j = 0; j < G; ++j) dhb += Row<T, N>(dm + static_cast<size_t>(i0 + j) * n, n) * eRow(j);
    return;
  }
  rows::normBackwardGroup<N, G>(
      xhat, rstd, i0, n, g, part, part + n,
      [&](int j) { return dm + static_cast<size_t>(i0 + j) * n; },
      [&](int i, Row<T, N>& d, const ConstRow<T, N>&) {
        const auto er = eRow(i - i0);
        dhb += d * er;
        d = d * hb * er * (T(1) - er);  // through the merge and the sigmoid
      },
      [&](int, const Row<T, N>& d) {
        if (sumPrev) dsum += d;
      });
}

}  // namespace

template <class T>
EmbeddingMerge<T>::EmbeddingMerge(LayerNorm<T>* norm) : norm_(norm), dim_(norm->dim()) {
  if (norm->activation() != Activation::kSigmoid)
    throw std::invalid_argument("EmbeddingMerge: needs a Sigmoid LayerNorm (width " +
                                std::to_string(dim_) + ")");
  maxThreads_ = std::max(omp_get_num_procs(), omp_get_max_threads());
  partial_.assign(static_cast<size_t>(maxThreads_) * partialStride(dim_), T(0));
  scratch_.assign(static_cast<size_t>(maxThreads_) * kGroup * dim_, T(0));
}

template <class T>
void EmbeddingMerge<T>::forward(T* x, T* rstd, int rows, int r0, int nFrac, const T* h, T* e, T* m,
                                uint16_t* mBf16) const {
  if (!m && (!mBf16 || !std::is_same_v<T, float>))
    throw std::invalid_argument("EmbeddingMerge::forward: no buffer for the merge");
  const int n = dim_;
  const T* g = norm_->gamma();
  const T* b = norm_->beta();
  const T eps = static_cast<T>(norm_->eps());
  // Without e kept, a group's embedding rows live in the thread's scratch.
  T* scratch = scratch_.data();
  auto eRows = [&](int t) { return e ? e : scratch + static_cast<size_t>(t) * kGroup * n; };
  withWidth(n, [&](auto width) {
    constexpr int N = decltype(width)::value;
    const int groups = rows / kGroup;
#pragma omp parallel for schedule(static) if (rows >= rows::kParallelRows)
    for (int q = 0; q < groups; ++q)
      forwardGroup<N, kGroup>(x, rstd, q * kGroup, n, g, b, eps, r0, nFrac, h,
                              eRows(omp_get_thread_num()), e != nullptr, m, mBf16);
    for (int i = groups * kGroup; i < rows; ++i)
      forwardGroup<N, 1>(x, rstd, i, n, g, b, eps, r0, nFrac, h, eRows(0), e != nullptr, m, mBf16);
  });
}

template <class T>
void EmbeddingMerge<T>::backward(const T* xhat, const T* rstd, const T* e, bool sharedE, T* dm,
                                 int rows, int r0, int nFrac, const T* h, T* dh, bool paramGrad,
                                 T* prevBias) {
  if (sharedE && paramGrad)
    throw std::logic_error("EmbeddingMerge::backward: a shared embedding has no gradient here");
  if (r0 % nFrac || rows % nFrac)
    throw std::invalid_argument("EmbeddingMerge::backward: rows must be whole base rows");
  const int n = dim_;
  const T* g = norm_->gamma();
  const size_t stride = partialStride(n);
  const int nb = rows / nFrac, b0 = r0 / nFrac;
  const int nThreads = nb >= 16 ? rows::teamSize(rows, maxThreads_) : 1;
  const bool sumPrev = paramGrad && prevBias;
  T* partial = partial_.data();
  std::fill(partial, partial + nThreads * stride, T(0));
  withWidth(n, [&](auto width) {
    constexpr int N = decltype(width)::value;
    const int groups = nFrac / kGroup;
    // Whole base rows per thread: each dh row has one writer.
#pragma omp parallel for schedule(static) num_threads(nThreads)
    for (int b = 0; b < nb; ++b) {
      T* part = partial + omp_get_thread_num() * stride;
      const T* hb = h + static_cast<size_t>(b0 + b) * n;
      T* dhb = dh + static_cast<size_t>(b0 + b) * n;
      std::fill(dhb, dhb + n, T(0));
      const int i = b * nFrac;
      for (int q = 0; q < groups; ++q)
        backwardGroup<N, kGroup>(xhat, rstd, e, sharedE, dm, i + q * kGroup, q * kGroup, n, g, hb,
                                 dhb, part, paramGrad, sumPrev);
      for (int f = groups * kGroup; f < nFrac; ++f)
        backwardGroup<N, 1>(xhat, rstd, e, sharedE, dm, i + f, f, n, g, hb, dhb, part, paramGrad,
                            sumPrev);
    }
  });
  if (!paramGrad) return;
  T* dgamma = norm_->gammaGrad();
  T* dbeta = norm_->betaGrad();
  for (int t = 0; t < nThreads; ++t) {
    const T* p = partial + t * stride;
    for (int i = 0; i < n; ++i) dgamma[i] += p[i], dbeta[i] += p[n + i];
    if (sumPrev)
      for (int i = 0; i < n; ++i) prevBias[i] += p[2 * n + i];
  }
}

template class EmbeddingMerge<float>;
template class EmbeddingMerge<double>;

}  // namespace nn
}  // namespace e2dc
