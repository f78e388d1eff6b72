#include "e2dc/nn/layer_norm.h"

#include <omp.h>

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

template <class T>
void LayerNorm<T>::forward(T* x, T* rstd, int rows, T* y) const {
  const T* g = ps_->value(gOff_);
  const T* b = ps_->value(bOff_);
  const int n = dim_;
  const T invN = T(1) / T(n);
  const T eps = static_cast<T>(eps_);
  const Activation act = act_;
#pragma omp parallel for schedule(static) if (rows >= 512)
  for (int r = 0; r < rows; ++r) {
    T* xr = x + static_cast<size_t>(r) * n;
    T* yr = y + static_cast<size_t>(r) * n;
    T mean = 0;
    for (int i = 0; i < n; ++i) mean += xr[i];
    mean *= invN;
    T var = 0;
    for (int i = 0; i < n; ++i) {
      const T d = xr[i] - mean;
      var += d * d;
    }
    var *= invN;
    const T rs = T(1) / std::sqrt(var + eps);
    rstd[r] = rs;
    for (int i = 0; i < n; ++i) {
      const T xh = (xr[i] - mean) * rs;
      xr[i] = xh;
      yr[i] = activate(act, g[i] * xh + b[i]);
    }
  }
}

template <class T>
void LayerNorm<T>::backward(const T* xhat, const T* rstd, const T* y, T* dy, int rows,
                            bool paramGrad) {
  const T* g = ps_->value(gOff_);
  const int n = dim_;
  const T invN = T(1) / T(n);
  const Activation act = act_;
  const int nThreads = rows >= 512 ? std::min(omp_get_max_threads(), maxThreads_) : 1;
  // Per-thread partial sums of dgamma/dbeta, combined in a fixed order: same bits for a given
  // thread count, whatever the scheduling.
  T* partial = partial_.data();
  if (paramGrad) std::fill(partial, partial + static_cast<size_t>(nThreads) * 2 * n, T(0));
#pragma omp parallel num_threads(nThreads)
  {
    const int t = omp_get_thread_num();
    T* dg = paramGrad ? partial + static_cast<size_t>(t) * 2 * n : nullptr;
    T* db = paramGrad ? dg + n : nullptr;
#pragma omp for schedule(static)
    for (int r = 0; r < rows; ++r) {
      const T* xr = xhat + static_cast<size_t>(r) * n;
      const T* yr = y + static_cast<size_t>(r) * n;
      T* dr = dy + static_cast<size_t>(r) * n;
      T sum = 0, sumX = 0;
      for (int i = 0; i < n; ++i) {
        const T dz = activationGrad(act, yr[i], dr[i]);  // gradient before the activation
        if (paramGrad) {
          dg[i] += dz * xr[i];
          db[i] += dz;
        }
        const T dxh = dz * g[i];
        dr[i] = dxh;
        sum += dxh;
        sumX += dxh * xr[i];
      }
      const T meanD = sum * invN, meanDX = sumX * invN;
      const T rs = rstd[r];
      for (int i = 0; i < n; ++i) dr[i] = rs * (dr[i] - meanD - xr[i] * meanDX);
    }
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
