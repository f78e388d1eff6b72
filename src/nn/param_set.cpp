#include "e2dc/nn/param_set.h"

#include <cmath>
#include <stdexcept>

namespace e2dc {
namespace nn {

template <class T>
size_t ParamSet<T>::add(const std::string& name, int rows, int cols) {
  if (finalized_) throw std::logic_error("ParamSet::add after finalize: " + name);
  if (rows <= 0 || cols <= 0) throw std::invalid_argument("ParamSet: empty tensor " + name);
  TensorInfo t;
  t.name = name;
  t.rows = rows;
  t.cols = cols;
  t.offset = size_;
  size_ += t.size();
  layout_.push_back(t);
  return t.offset;
}

template <class T>
void ParamSet<T>::finalize() {
  value_.assign(size_, T(0));
  grad_.assign(size_, T(0));
  finalized_ = true;
}

template <class T>
void ParamSet<T>::zeroGrad() {
  std::fill(grad_.begin(), grad_.end(), T(0));
}

template <class T>
void ParamSet<T>::copyFrom(const ParamSet& other) {
  if (!sameLayout(other)) throw std::invalid_argument("ParamSet::copyFrom: layouts differ");
  value_ = other.value_;
}

template <class T>
void ParamSet<T>::softUpdateFrom(const ParamSet& other, T tau) {
  if (!sameLayout(other)) throw std::invalid_argument("ParamSet::softUpdateFrom: layouts differ");
  const T keep = T(1) - tau;
  const T* src = other.value_.data();
  T* dst = value_.data();
  for (size_t i = 0; i < size_; ++i) dst[i] = keep * dst[i] + tau * src[i];
}

template <class T>
bool ParamSet<T>::allFinite() const {
  for (const T& v : value_)
    if (!std::isfinite(v)) return false;
  return true;
}

template class ParamSet<float>;
template class ParamSet<double>;

}  // namespace nn
}  // namespace e2dc
