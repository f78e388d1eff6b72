// Fully connected layer y = x W^T + b on row-major blocks (rows x in) -> (rows x out).
// W is (out x in) as in PyTorch, so weight snapshots read the same way.
// In float, the large products (rows >= 32, in and out >= 16) run on oneDNN matmul primitives
// (nn::MatMul), one set per row count, created the first time a row count is seen (or by
// prepare()) for the core's thread count and the network's precision (ParamSet::precision());
// double and the small products run on Eigen.
#pragma once

#include <memory>
#include <string>

#include "e2dc/nn/param_set.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace nn {

struct LinearKernels;

template <class T>
class Linear {
 public:
  Linear();
  Linear(ParamSet<T>* params, const std::string& name, int in, int out);
  Linear(Linear&&) noexcept;
  Linear& operator=(Linear&&) noexcept;
  ~Linear();

  int in() const { return in_; }
  int out() const { return out_; }
  const T* weight() const { return ps_->value(wOff_); }
  const T* bias() const { return ps_->value(bOff_); }
  T* weight() { return ps_->value(wOff_); }
  T* bias() { return ps_->value(bOff_); }
  T* weightGrad() { return ps_->grad(wOff_); }
  T* biasGrad() { return ps_->grad(bOff_); }

  // W ~ U(-wBound, wBound), b ~ U(-bBound, bBound).
  void initUniform(Rng& rng, double wBound, double bBound);
  // PyTorch's default: both ~ U(+-1/sqrt(in)).
  void initDefault(Rng& rng);
  // rlkit's hidden layers: fanin_init, whose "fan-in" is weight.size(0), the OUTPUT width, so
  // W ~ U(+-1/sqrt(out)); biases 0.1.
  void initRlkitHidden(Rng& rng);
  void setBias(T value);

  // Creates the oneDNN products for blocks of `rows` rows now (at the current thread count and
  // precision), so that the first forward/backward with that many rows allocates nothing.
  void prepare(int rows);

  // y (rows x out) = x (rows x in) W^T + b.
  void forward(const T* x, int rows, T* y) const;
  // When this product runs in bfloat16 for `rows` rows: the (rows x in) buffer of its bf16 input,
  // which a caller may fill (toBfloat16) instead of writing x in f32, then call
  // forwardBf16(x, rows, y), x naming the input for backward(); else null.
  uint16_t* bf16Input(int rows);
  void forwardBf16(const T* x, int rows, T* y);
  // The same products on a caller-held bf16 copy xb (rows x in) of the input, for a caller that
  // keeps the copies of several blocks of rows (the critic's row tiles); only where bf16Input(rows)
  // is not null. The backward takes the xb of that block's forward. convertWeights: make W's bf16
  // copy anew; a caller passes false only where W is unchanged since a call that made it (the
  // later tiles of one pass).
  void forwardFromBf16(const uint16_t* xb, int rows, T* y, bool convertWeights);
  void backwardFromBf16(const uint16_t* xb, const T* dy, int rows, T* dx, bool paramGrad,
                        bool convertWeights);
  // backwardFromBf16() given dy's bf16 copy dyb (rows x out) instead of dy, for a caller that
  // makes that copy and sums the bias gradient into biasGrad() on its own pass over dy: only the
  // products run here.
  void backwardFromBf16Grad(const uint16_t* xb, const uint16_t* dyb, int rows, T* dx,
                            bool paramGrad, bool convertWeights);
  // Given dy (rows x out), with x the input of the last forward(), unchanged since: accumulates
  // dW += dy^T x and db += colsum(dy) when paramGrad, and writes dx (rows x in) = dy W when dx is
  // not null.
  void backward(const T* x, const T* dy, int rows, T* dx, bool paramGrad);
  // backward() without db, for a caller that sums colsum(dy) into biasGrad() on its own pass.
  void backwardNoBias(const T* x, const T* dy, int rows, T* dx, bool paramGrad);

 private:
  ParamSet<T>* ps_ = nullptr;
  int in_ = 0, out_ = 0;
  size_t wOff_ = 0, bOff_ = 0;
  void backwardImpl(const T* x, const T* dy, int rows, T* dx, bool paramGrad, bool biasGrad);

  std::unique_ptr<LinearKernels> kernels_;  // float only
};

}  // namespace nn
}  // namespace e2dc
