#include "e2dc/nn/linear.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "e2dc/nn/matrix.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace nn {

template <class T>
Linear<T>::Linear(ParamSet<T>* params, const std::string& name, int in, int out)
    : ps_(params), in_(in), out_(out) {
  wOff_ = params->add(name + ".weight", out, in);
  bOff_ = params->add(name + ".bias", 1, out);
}

template <class T>
void Linear<T>::initUniform(Rng& rng, double wBound, double bBound) {
  T* w = weight();
  for (int i = 0; i < in_ * out_; ++i) w[i] = static_cast<T>(rng.uniform(-wBound, wBound));
  T* b = bias();
  for (int i = 0; i < out_; ++i) b[i] = static_cast<T>(rng.uniform(-bBound, bBound));
}

template <class T>
void Linear<T>::initDefault(Rng& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  initUniform(rng, bound, bound);
}

template <class T>
void Linear<T>::setBias(T value) {
  T* b = bias();
  for (int i = 0; i < out_; ++i) b[i] = value;
}

namespace {

// Products worth splitting across threads (multiply-adds); smaller ones run on one thread.
constexpr double kParallelWork = 2e6;

// Runs f(begin, end) on contiguous chunks of [0, n), one per thread, with boundaries on multiples
// of 16 rows. Each chunk is an independent single-threaded Eigen product (Eigen does not nest
// threads), which packs its blocks on the stack: no heap allocation, whatever the thread count,
// and the same bits for a given thread count.
template <class F>
void forChunks(int n, double work, F f) {
  const int t = threads();
  if (t <= 1 || work < kParallelWork || n < 32) {
    f(0, n);
    return;
  }
#pragma omp parallel num_threads(t)
  {
    const int p = omp_get_num_threads(), i = omp_get_thread_num();
    const int per = ((n + p - 1) / p + 15) / 16 * 16;
    const int a = std::min(n, i * per), b = std::min(n, a + per);
    if (b > a) f(a, b);
  }
}

}  // namespace

template <class T>
void Linear<T>::forward(const T* x, int rows, T* y) const {
  ConstMatMap<T> X(x, rows, in_);
  ConstMatMap<T> W(weight(), out_, in_);
  ConstRowVecMap<T> b(bias(), out_);
  MatMap<T> Y(y, rows, out_);
  forChunks(rows, static_cast<double>(rows) * in_ * out_, [&](int r0, int r1) {
    auto Yb = Y.middleRows(r0, r1 - r0);
    Yb.noalias() = X.middleRows(r0, r1 - r0) * W.transpose();
    Yb.rowwise() += b;
  });
}

template <class T>
void Linear<T>::backward(const T* x, const T* dy, int rows, T* dx, bool paramGrad) {
  ConstMatMap<T> dY(dy, rows, out_);
  ConstMatMap<T> W(weight(), out_, in_);
  const double work = static_cast<double>(rows) * in_ * out_;
  if (paramGrad) {
    // Split over the output units: each thread owns whole rows of dW and entries of db.
    ConstMatMap<T> X(x, rows, in_);
    MatMap<T> dW(ps_->grad(wOff_), out_, in_);
    RowVecMap<T> db(ps_->grad(bOff_), out_);
    forChunks(out_, work, [&](int o0, int o1) {
      const int n = o1 - o0;
      dW.middleRows(o0, n).noalias() += dY.middleCols(o0, n).transpose() * X;
      // Row by row: contiguous, vectorised adds (a column-wise sum would stride across rows).
      auto dbSeg = db.segment(o0, n);
      for (int r = 0; r < rows; ++r) dbSeg += dY.row(r).segment(o0, n);
    });
  }
  if (dx) {
    MatMap<T> dX(dx, rows, in_);
    forChunks(rows, work, [&](int r0, int r1) {
      dX.middleRows(r0, r1 - r0).noalias() = dY.middleRows(r0, r1 - r0) * W;
    });
  }
}

template class Linear<float>;
template class Linear<double>;

}  // namespace nn
}  // namespace e2dc
