#include "e2dc/nn/adam.h"

#include <cmath>

namespace e2dc {
namespace nn {

template <class T>
void Adam<T>::step(T* params, const T* grads) {
  ++t_;
  const double bc1 = 1.0 - std::pow(config_.beta1, static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(config_.beta2, static_cast<double>(t_));
  const T b1 = static_cast<T>(config_.beta1), b2 = static_cast<T>(config_.beta2);
  const T stepSize = static_cast<T>(config_.lr / bc1);
  const T invSqrtBc2 = static_cast<T>(1.0 / std::sqrt(bc2));
  const T eps = static_cast<T>(config_.eps);
  const size_t n = m_.size();
  T* m = m_.data();
  T* v = v_.data();
  for (size_t i = 0; i < n; ++i) {
    const T g = grads[i];
    m[i] = b1 * m[i] + (T(1) - b1) * g;
    v[i] = b2 * v[i] + (T(1) - b2) * g * g;
    params[i] -= stepSize * m[i] / (std::sqrt(v[i]) * invSqrtBc2 + eps);
  }
}

template class Adam<float>;
template class Adam<double>;

}  // namespace nn
}  // namespace e2dc
