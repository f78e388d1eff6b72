// The quantile critic's last layers, LayerNorm -> ReLU -> Linear(H -> 1), fused into one pass over
// the rows each way. Its layers own the parameters (names, order and initialisation stay theirs);
// the head only runs them. The ReLU's output is never stored: the backward recomputes it from
// the normalised rows, which is cheaper than writing and reading back a (rows x H) buffer, and
// the gradient that leaves the norm is written once, in f32 or straight into the bf16 operand of
// the product before it, with that product's bias gradient summed on the way.
#pragma once

#include <cstdint>

#include "e2dc/nn/layer_norm.h"
#include "e2dc/nn/linear.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace nn {

template <class T>
class NormHead {
 public:
  NormHead() = default;
  // norm: H wide with a ReLU; out: H -> 1. Both must outlive the head.
  NormHead(LayerNorm<T>* norm, Linear<T>* out);

  // x (rows x H), the norm's input, is normalised in place (xhat, which backward needs); rstd
  // (rows) receives 1/sqrt(var + eps); z (rows) = out(ReLU(gamma * xhat + beta)).
  void forward(T* x, T* rstd, int rows, T* z) const;

  // Given dz (rows), the gradient of z, with xhat and rstd from forward(): writes the gradient of
  // the norm's input x to dx (rows x H, f32) or, when dx is null, to dxBf16 (bf16). When prevBias
  // is not null, adds colsum(gradient of x) to it (the bias gradient of the product that made
  // x). Accumulates the norm's and the output layer's parameter gradients when paramGrad.
  void backward(const T* xhat, const T* rstd, const T* dz, int rows, bool paramGrad, T* dx,
                uint16_t* dxBf16, T* prevBias);

 private:
  LayerNorm<T>* norm_ = nullptr;
  Linear<T>* out_ = nullptr;
  int dim_ = 0;
  int maxThreads_ = 1;
  // Per thread, sized once: the parameter-gradient sums (dgamma, dbeta, dW of the output layer,
  // colsum of dx; H each, then the output bias) and the rows of one group when dx is not kept.
  AlignedVector<T> partial_, scratch_;
};

}  // namespace nn
}  // namespace e2dc
