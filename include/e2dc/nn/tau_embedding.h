// The critic's quantile-fraction embedding: phi_i(tau) = cos(pi * i * tau), i = 1..E, then
// Sigmoid(LayerNorm(Linear(E -> H))). One row per (sample, fraction).
#pragma once

#include <cstdint>
#include <string>

#include "e2dc/nn/layer_norm.h"
#include "e2dc/nn/linear.h"

namespace e2dc {
namespace nn {

template <class T>
class TauEmbedding {
 public:
  // The buffers one forward pass fills and its backward pass reads, each (rows x ...).
  struct Buffers {
    T* cosines;  // rows x E
    T* xhat;     // rows x H (normalised pre-activation)
    T* rstd;     // rows
    T* out;      // rows x H (the embedding)
  };

  TauEmbedding() = default;
  TauEmbedding(ParamSet<T>* params, const std::string& name, int embedDim, int hidden);

  int embedDim() const { return embed_; }
  int hidden() const { return linear_.out(); }
  void init(Rng& rng);
  // Linear::prepare() for blocks of `rows` fractions.
  void prepare(int rows) { linear_.prepare(rows); }

  // cos(pi i tau), i = 1..embedDim, per row: in double to about 1e-15, in float within 3e-7. In
  // float, cosinesBf16 (rows x embedDim) receives each feature's toBfloat16() from the same pass
  // unless it is null; in double it must be null.
  static void cosineFeatures(const T* tau, int rows, int embedDim, T* cosines,
                             uint16_t* cosinesBf16 = nullptr);
  // The features (rows x E) into cosines and the linear layer's output into x (rows x H): where
  // that product runs in bfloat16, its bf16 operand is written by the features' pass.
  void projectFeatures(const T* tau, int rows, T* cosines, T* x);
  void forward(const T* tau, int rows, const Buffers& b);
  // dOut (rows x H) is consumed (overwritten). Accumulates parameter gradients only: the fractions
  // are inputs that need no gradient.
  void backward(const Buffers& b, T* dOut, int rows);

  const Linear<T>& linear() const { return linear_; }
  // The layers, for a caller that runs the norm fused with what follows (nn::EmbeddingMerge).
  Linear<T>& linear() { return linear_; }
  LayerNorm<T>& norm() { return norm_; }

 private:
  int embed_ = 0;
  Linear<T> linear_;
  LayerNorm<T> norm_;
};

}  // namespace nn
}  // namespace e2dc
