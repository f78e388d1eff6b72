// The IQN quantile critic Z(s, a, tau) of the DSAC reference:
//   h = ReLU(LN(Linear(obs+act -> H)))                (one row per (s, a))
//   e = Sigmoid(LN(Linear(cos(pi i tau), i=1..E -> H)))  (one row per (s, a, tau))
//   g = ReLU(LN(Linear(H -> H)(e * h)))               (h broadcast over that row's fractions)
//   Z = Linear(H -> 1)(g)
// The merge and head layers run over nBase*nFrac rows: that product is where the time goes.
#pragma once

#include <string>
#include <vector>

#include "e2dc/nn/layer_norm.h"
#include "e2dc/nn/linear.h"
#include "e2dc/nn/tau_embedding.h"
#include "e2dc/rl/critic.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace rl {

template <class T>
class QuantileCritic : public Critic<T> {
 public:
  QuantileCritic(int obsDim, int actDim, int hidden, int embedDim, int maxBase, int maxRows);

  nn::ParamSet<T>& params() override { return params_; }
  const nn::ParamSet<T>& params() const override { return params_; }
  void init(Rng& rng) override;
  bool isQuantile() const override { return true; }
  int inputDim() const override { return inputDim_; }
  int maxBase() const override { return maxBase_; }
  int maxRows() const override { return maxRows_; }

  void forward(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) override;
  void backward(const T* dOut, bool paramGrad, T* dSa) override;

  // Precomputes the tau embedding of n fixed fractions (e.g. the actor's midpoints) into emb
  // (n x H), so repeated decisions skip that branch.
  void embedFractions(const T* tauHat, int n, T* emb) override;
  // forward() with a precomputed embedding shared by every base row (inference only).
  void forwardWithEmbedding(const T* sa, const T* emb, int nBase, int nFrac, T* out) override;
  int embeddingWidth() const override { return hidden_; }

 private:
  void head(int nBase, int nFrac, const T* emb, T* out);

  int inputDim_, hidden_, embedDim_, maxBase_, maxRows_;
  nn::ParamSet<T> params_;
  nn::Linear<T> baseLinear_;
  nn::LayerNorm<T> baseNorm_;
  nn::TauEmbedding<T> tau_;
  nn::Linear<T> mergeLinear_;
  nn::LayerNorm<T> mergeNorm_;
  nn::Linear<T> out_;

  // Workspace, sized once. Base rows: sa, xhat, rstd, h, dh. Value rows: the rest.
  AlignedVector<T> sa_, baseXhat_, baseRstd_, h_, dh_;
  AlignedVector<T> cos_, tauXhat_, tauRstd_, emb_, merged_, headXhat_, headRstd_, g_;
  AlignedVector<T> dG_, dMerged_;
  int nBase_ = 0, nFrac_ = 0;
  bool sharedEmbedding_ = false;
};

}  // namespace rl
}  // namespace e2dc
