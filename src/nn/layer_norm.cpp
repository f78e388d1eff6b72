#include "e2dc/nn/layer_norm.h"

#include <omp.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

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

template <class T>
using RowArray = Eigen::Map<Eigen::Array<T, 1, Eigen::Dynamic>, Eigen::Unaligned>;
template <class T>
using ConstRowArray = Eigen::Map<const Eigen::Array<T, 1, Eigen::Dynamic>, Eigen::Unaligned>;

// y = act(v), vectorised by Eigen (its exp is its own, not libm's).
template <Activation A, class T, class V>
void applyActivation(const V& v, RowArray<T>& y) {
  if constexpr (A == Activation::kReLU) {
    y = v.max(T(0));
  } else if constexpr (A == Activation::kSigmoid) {
    y = T(1) / (T(1) + (-v).exp());
  } else {
    y = v;
  }
}

template <Activation A, class T>
void forwardRows(T* x, T* rstd, int rows, int n, const T* g, const T* b, T eps, T* y) {
  ConstRowArray<T> gamma(g, n), beta(b, n);
#pragma omp parallel for schedule(static) if (rows >= 512)
  for (int r = 0; r < rows; ++r) {
    RowArray<T> xr(x + static_cast<size_t>(r) * n, n);
    RowArray<T> yr(y + static_cast<size_t>(r) * n, n);
    const T mean = xr.mean();
    xr -= mean;
    const T rs = T(1) / std::sqrt(xr.square().mean() + eps);
    rstd[r] = rs;
    xr *= rs;
    applyActivation<A, T>(gamma * xr + beta, yr);
  }
}

// dz = dL/d(pre-activation) from dy and y = act(z).
template <Activation A, class T>
void activationGradRow(const ConstRowArray<T>& y, RowArray<T>& d) {
  if constexpr (A == Activation::kReLU) {
    d = (y > T(0)).select(d, T(0));
  } else if constexpr (A == Activation::kSigmoid) {
    d = d * y * (T(1) - y);
  }
}

template <Activation A, class T>
void backwardRows(const T* xhat, const T* rstd, const T* y, T* dy, int rows, int n, const T* g,
                  T* partial, int nThreads, bool paramGrad) {
  ConstRowArray<T> gamma(g, n);
  const T invN = T(1) / T(n);
#pragma omp parallel num_threads(nThreads)
  {
    const int t = omp_get_thread_num();
    RowArray<T> dg(partial + static_cast<size_t>(t) * 2 * n, n);
    RowArray<T> db(partial + static_cast<size_t>(t) * 2 * n + n, n);
#pragma omp for schedule(static)
    for (int r = 0; r < rows; ++r) {
      ConstRowArray<T> xr(xhat + static_cast<size_t>(r) * n, n);
      ConstRowArray<T> yr(y + static_cast<size_t>(r) * n, n);
      RowArray<T> dr(dy + static_cast<size_t>(r) * n, n);
      activationGradRow<A, T>(yr, dr);
      if (paramGrad) {
        dg += dr * xr;
        db += dr;
      }
      dr *= gamma;  // now d xhat
      const T meanD = dr.sum() * invN;
      const T meanDX = (dr * xr).sum() * invN;
      dr = rstd[r] * (dr - meanD - xr * meanDX);
    }
  }
}

}  // namespace

template <class T>
void LayerNorm<T>::forward(T* x, T* rstd, int rows, T* y) const {
  const T* g = ps_->value(gOff_);
  const T* b = ps_->value(bOff_);
  const T eps = static_cast<T>(eps_);
  switch (act_) {
    case Activation::kReLU:
      return forwardRows<Activation::kReLU>(x, rstd, rows, dim_, g, b, eps, y);
    case Activation::kSigmoid:
      return forwardRows<Activation::kSigmoid>(x, rstd, rows, dim_, g, b, eps, y);
    default:
      return forwardRows<Activation::kNone>(x, rstd, rows, dim_, g, b, eps, y);
  }
}

template <class T>
void LayerNorm<T>::backward(const T* xhat, const T* rstd, const T* y, T* dy, int rows,
                            bool paramGrad) {
  const T* g = ps_->value(gOff_);
  const int n = dim_;
  const int nThreads = rows >= 512 ? std::min(omp_get_max_threads(), maxThreads_) : 1;
  // Per-thread partial sums of dgamma/dbeta, combined in a fixed order: same bits for a given
  // thread count, whatever the scheduling.
  T* partial = partial_.data();
  std::fill(partial, partial + static_cast<size_t>(nThreads) * 2 * n, T(0));
  switch (act_) {
    case Activation::kReLU:
      backwardRows<Activation::kReLU>(xhat, rstd, y, dy, rows, n, g, partial, nThreads, paramGrad);
      break;
    case Activation::kSigmoid:
      backwardRows<Activation::kSigmoid>(xhat, rstd, y, dy, rows, n, g, partial, nThreads,
                                         paramGrad);
      break;
    default:
      backwardRows<Activation::kNone>(xhat, rstd, y, dy, rows, n, g, partial, nThreads, paramGrad);
  }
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
