#include "e2dc/nn/layer_norm.h"

// GCC 12 warns inside its own AVX-512 headers (the _mm256_undefined_pd() they use) once Eigen's
// double reductions are inlined into these kernels; the warning is about the header, not this code.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include <omp.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

#include "row_kernels.h"

namespace e2dc {
namespace nn {

template <class T>
LayerNorm<T>::LayerNorm(ParamSet<T>* params, const std::string& name, int dim, Activation act,
                        double eps)
    : ps_(params), dim_(dim), act_(act), eps_(eps) {
  gOff_ = params->add(name + ".gamma", 1, dim);
  bOff_ = params->add(name + ".beta", 1, dim);
  maxThreads_ = std::max(omp_get_num_procs(), omp_get_max_threads());
  partial_.assign(static_cast<size_t>(maxThreads_) * 2 * dim, T(0));
}

template <class T>
void LayerNorm<T>::init() {
  T* g = ps_->value(gOff_);
  T* b = ps_->value(bOff_);
  for (int i = 0; i < dim_; ++i) g[i] = T(1), b[i] = T(0);
}

namespace {

using rows::ConstRow;
using rows::kGroup;
using rows::Row;
using rows::withWidth;

// y = act(v), vectorised by Eigen (its exp is its own, not libm's).
template <Activation A, class V, class Y>
void applyActivation(const V& v, Y& y) {
  using T = typename Y::Scalar;
  if constexpr (A == Activation::kReLU) {
    y = v.max(T(0));
  } else if constexpr (A == Activation::kSigmoid) {
    y = T(1) / (T(1) + (-v).exp());
  } else {
    y = v;
  }
}

template <Activation A, int N, int G, class T>
E2DC_FLATTEN void forwardGroup(T* x, T* rstd, int r0, int n, const T* g, const T* b, T eps, T* y) {
  ConstRow<T, N> gamma(g, n), beta(b, n);
  rows::normaliseGroup<N, G>(x, rstd, r0, n, eps, [&](int r, const Row<T, N>& xr) {
    Row<T, N> yr(y + static_cast<size_t>(r) * n, n);
    applyActivation<A>(gamma * xr + beta, yr);
  });
}

template <Activation A, int N, class T>
void forwardRows(T* x, T* rstd, int rows, int n, const T* g, const T* b, T eps, T* y) {
  const int groups = rows / kGroup;
#pragma omp parallel for schedule(static) if (rows >= rows::kParallelRows)
  for (int q = 0; q < groups; ++q) forwardGroup<A, N, kGroup>(x, rstd, q * kGroup, n, g, b, eps, y);
  for (int r = groups * kGroup; r < rows; ++r) forwardGroup<A, N, 1>(x, rstd, r, n, g, b, eps, y);
}

// dz = dL/d(pre-activation) from dy and y = act(z).
template <Activation A, class Y, class D>
void activationGradRow(const Y& y, D& d) {
  using T = typename D::Scalar;
  if constexpr (A == Activation::kReLU) {
    d = (y > T(0)).select(d, T(0));
  } else if constexpr (A == Activation::kSigmoid) {
    d = d * y * (T(1) - y);
  }
}

// The backward of G rows from r0; dgamma, dbeta summed into dg, db row by row in order.
template <Activation A, int N, int G, class T>
E2DC_FLATTEN void backwardGroup(const T* xhat, const T* rstd, const T* y, T* dy, int r0, int n,
                                const T* g, T* dg, T* db, bool paramGrad) {
  rows::normBackwardGroup<N, G>(
      xhat, rstd, r0, n, g, paramGrad ? dg : nullptr, db,
      [&](int j) { return dy + static_cast<size_t>(r0 + j) * n; },
      [&](int r, Row<T, N>& d, const ConstRow<T, N>&) {
        activationGradRow<A>(ConstRow<T, N>(y + static_cast<size_t>(r) * n, n), d);
      },
      [](int, const Row<T, N>&) {});
}

template <Activation A, int N, class T>
void backwardRows(const T* xhat, const T* rstd, const T* y, T* dy, int rows, int n, const T* g,
                  T* partial, int nThreads, bool paramGrad) {
  const int groups = rows / kGroup;
#pragma omp parallel num_threads(nThreads)
  {
    T* dg = partial + static_cast<size_t>(omp_get_thread_num()) * 2 * n;
#pragma omp for schedule(static)
    for (int q = 0; q < groups; ++q)
      backwardGroup<A, N, kGroup>(xhat, rstd, y, dy, q * kGroup, n, g, dg, dg + n, paramGrad);
  }
  // The last rows into the first thread's sums, after its own: a fixed order.
  for (int r = groups * kGroup; r < rows; ++r)
    backwardGroup<A, N, 1>(xhat, rstd, y, dy, r, n, g, partial, partial + n, paramGrad);
}

}  // namespace

template <class T>
void LayerNorm<T>::forward(T* x, T* rstd, int rows, T* y) const {
  const T* g = ps_->value(gOff_);
  const T* b = ps_->value(bOff_);
  const T eps = static_cast<T>(eps_);
  const int n = dim_;
  const Activation act = act_;
  withWidth(n, [&](auto width) {
    constexpr int N = decltype(width)::value;
    switch (act) {
      case Activation::kReLU:
        return forwardRows<Activation::kReLU, N>(x, rstd, rows, n, g, b, eps, y);
      case Activation::kSigmoid:
        return forwardRows<Activation::kSigmoid, N>(x, rstd, rows, n, g, b, eps, y);
      default:
        return forwardRows<Activation::kNone, N>(x, rstd, rows, n, g, b, eps, y);
    }
  });
}

template <class T>
void LayerNorm<T>::backward(const T* xhat, const T* rstd, const T* y, T* dy, int rows,
                            bool paramGrad) {
  const T* g = ps_->value(gOff_);
  const int n = dim_;
  const int nThreads = rows::teamSize(rows, maxThreads_);
  // Per-thread partial sums of dgamma/dbeta, combined in a fixed order: same bits for a given
  // thread count, whatever the scheduling.
  T* partial = partial_.data();
  std::fill(partial, partial + static_cast<size_t>(nThreads) * 2 * n, T(0));
  const Activation act = act_;
  withWidth(n, [&](auto width) {
    constexpr int N = decltype(width)::value;
    switch (act) {
      case Activation::kReLU:
        return backwardRows<Activation::kReLU, N>(xhat, rstd, y, dy, rows, n, g, partial, nThreads,
                                                  paramGrad);
      case Activation::kSigmoid:
        return backwardRows<Activation::kSigmoid, N>(xhat, rstd, y, dy, rows, n, g, partial,
                                                     nThreads, paramGrad);
      default:
        return backwardRows<Activation::kNone, N>(xhat, rstd, y, dy, rows, n, g, partial, nThreads,
                                                  paramGrad);
    }
  });
  if (paramGrad) {
    T* dgOut = ps_->grad(gOff_);
    T* dbOut = ps_->grad(bOff_);
    for (int t = 0; t < nThreads; ++t) {
      const T* dg = partial + static_cast<size_t>(t) * 2 * n;
      for (int i = 0; i < n; ++i) dgOut[i] += dg[i], dbOut[i] += dg[n + i];
    }
  }
}

template class LayerNorm<float>;
template class LayerNorm<double>;

}  // namespace nn
}  // namespace e2dc
