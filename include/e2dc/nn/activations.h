// Elementwise activations on flat buffers. Backward passes take the forward *output* y, which is
// all ReLU and Sigmoid need, so no pre-activation copy is kept.
#pragma once

#include <cmath>
#include <cstddef>

namespace e2dc {
namespace nn {

enum class Activation { kNone, kReLU, kSigmoid };

template <class T>
inline T activate(Activation a, T x) {
  switch (a) {
    case Activation::kReLU:
      return x > T(0) ? x : T(0);
    case Activation::kSigmoid:
      return T(1) / (T(1) + std::exp(-x));
    default:
      return x;
  }
}

// dL/dx from dL/dy and y = act(x).
template <class T>
inline T activationGrad(Activation a, T y, T dy) {
  switch (a) {
    case Activation::kReLU:
      return y > T(0) ? dy : T(0);
    case Activation::kSigmoid:
      return dy * y * (T(1) - y);
    default:
      return dy;
  }
}

template <class T>
void activationForward(Activation a, const T* x, size_t n, T* y) {
  for (size_t i = 0; i < n; ++i) y[i] = activate(a, x[i]);
}

// dx may alias dy.
template <class T>
void activationBackward(Activation a, const T* y, const T* dy, size_t n, T* dx) {
  for (size_t i = 0; i < n; ++i) dx[i] = activationGrad(a, y[i], dy[i]);
}

}  // namespace nn
}  // namespace e2dc
