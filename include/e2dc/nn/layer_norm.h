// LayerNorm over each row's features (gamma, beta; eps 1e-5 as PyTorch), fused with the activation
// that follows it in the critic (ReLU or Sigmoid), so one pass over the block does both.
#pragma once

#include <string>
#include <vector>

#include "e2dc/nn/activations.h"
#include "e2dc/nn/param_set.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace nn {

template <class T>
class LayerNorm {
 public:
  LayerNorm() = default;
  LayerNorm(ParamSet<T>* params, const std::string& name, int dim, Activation act,
            double eps = 1e-5);

  int dim() const { return dim_; }
  Activation activation() const { return act_; }
  double eps() const { return eps_; }
  const T* gamma() const { return ps_->value(gOff_); }
  const T* beta() const { return ps_->value(bOff_); }
  T* gammaGrad() { return ps_->grad(gOff_); }
  T* betaGrad() { return ps_->grad(bOff_); }
  // gamma = 1, beta = 0.
  void init();

  // x (rows x dim) is normalised in place (it holds xhat afterwards, which backward needs);
  // rstd (rows) receives 1/sqrt(var + eps); y (rows x dim) = act(gamma * xhat + beta).
  void forward(T* x, T* rstd, int rows, T* y) const;
  // dy (rows x dim) is the gradient of y; it is overwritten with the gradient of the input x.
  // Accumulates dgamma, dbeta when paramGrad.
  void backward(const T* xhat, const T* rstd, const T* y, T* dy, int rows, bool paramGrad);

 private:
  ParamSet<T>* ps_ = nullptr;
  int dim_ = 0;
  Activation act_ = Activation::kNone;
  double eps_ = 1e-5;
  size_t gOff_ = 0, bOff_ = 0;
  int maxThreads_ = 1;
  AlignedVector<T> partial_;  // per-thread dgamma/dbeta sums, sized once
};

}  // namespace nn
}  // namespace e2dc
