#include "e2dc/nn/linear.h"

#include <cmath>

#include "e2dc/nn/matrix.h"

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

template <class T>
void Linear<T>::forward(const T* x, int rows, T* y) const {
  ConstMatMap<T> X(x, rows, in_);
  ConstMatMap<T> W(weight(), out_, in_);
  ConstRowVecMap<T> b(bias(), out_);
  MatMap<T> Y(y, rows, out_);
  Y.noalias() = X * W.transpose();
  Y.rowwise() += b;
}

template <class T>
void Linear<T>::backward(const T* x, const T* dy, int rows, T* dx, bool paramGrad) {
  ConstMatMap<T> dY(dy, rows, out_);
  ConstMatMap<T> W(weight(), out_, in_);
  if (paramGrad) {
    ConstMatMap<T> X(x, rows, in_);
    MatMap<T> dW(ps_->grad(wOff_), out_, in_);
    RowVecMap<T> db(ps_->grad(bOff_), out_);
    dW.noalias() += dY.transpose() * X;
    db += dY.colwise().sum();
  }
  if (dx) {
    MatMap<T> dX(dx, rows, in_);
    dX.noalias() = dY * W;
  }
}

template class Linear<float>;
template class Linear<double>;

}  // namespace nn
}  // namespace e2dc
