// The IQN quantile critic Z(s, a, tau) of the DSAC reference:
//   h = ReLU(LN(Linear(obs+act -> H)))                (one row per (s, a))
//   e = Sigmoid(LN(Linear(cos(pi i tau), i=1..E -> H)))  (one row per (s, a, tau))
//   g = ReLU(LN(Linear(H -> H)(e * h)))               (h broadcast over that row's fractions)
//   Z = Linear(H -> 1)(g)
// The per-fraction part (e to Z, nBase*nFrac rows) can run tile by tile, each tile whole base
// rows and at most tileRows() rows (or one base row), so that one tile's activations stay in
// cache from one layer to the next; the merge product there is where the time goes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "e2dc/nn/embedding_merge.h"
#include "e2dc/nn/layer_norm.h"
#include "e2dc/nn/linear.h"
#include "e2dc/nn/norm_head.h"
#include "e2dc/nn/split_input_linear.h"
#include "e2dc/nn/tau_embedding.h"
#include "e2dc/rl/critic.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace rl {

template <class T>
class QuantileCritic : public Critic<T> {
 public:
  // Rows per tile unless setTileRows() says otherwise (0: one pass over all rows): as many as keep
  // one (rows x hidden) float activation near 1 MB, 1024 rows at the paper's width 256 and 4096 at
  // the study's 64 (one pass for its batches). On the project's 2-core machine, with the fused
  // row kernels, 1024-row tiles made the paper's update 8-16% faster than one pass while tiles of
  // the study's passes made its update slower (bench/learner_bench.cpp, docs/performance.md).
  static constexpr int kTileFloats = 1 << 18;
  static int defaultTileRows(int hidden) { return std::max(1, kTileFloats / std::max(1, hidden)); }

  QuantileCritic(int obsDim, int actDim, int hidden, int embedDim, int maxBase, int maxRows);
  // The head holds pointers to this critic's layers.
  QuantileCritic(const QuantileCritic&) = delete;
  QuantileCritic& operator=(const QuantileCritic&) = delete;

  nn::ParamSet<T>& params() override { return params_; }
  const nn::ParamSet<T>& params() const override { return params_; }
  void init(Rng& rng) override;
  bool isQuantile() const override { return true; }
  int inputDim() const override { return inputDim_; }
  int maxBase() const override { return maxBase_; }
  int maxRows() const override { return maxRows_; }

  void forward(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) override;
  void backward(const T* dOut, bool paramGrad, T* dSa) override;
  void evaluate(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) override;
  void evaluateRepeated(const T* obs, const T* act, int nObs, int repeats, const T* tauHat,
                        int nFrac, T* out) override;
  void prepareRepeated(int nObs, int repeats) override;
  void setTileRows(int rows) override;
  int tileRows() const { return tileRows_; }

  // Precomputes the tau embedding of n fixed fractions (e.g. the actor's midpoints) into emb
  // (n x H), so repeated decisions skip that branch.
  void embedFractions(const T* tauHat, int n, T* emb) override;
  // forward() with a precomputed embedding shared by every base row (inference only).
  void forwardWithEmbedding(const T* sa, const T* emb, int nBase, int nFrac, T* out) override;
  int embeddingWidth() const override { return hidden_; }

 private:
  // Base rows per tile for nFrac fractions per base row.
  int tileBase(int nFrac) const;
  void prepareTiles();
  // Checks the row counts against the workspace and records the pass (sharedEmb: the embedding of
  // forwardWithEmbedding(), else null).
  void startPass(const char* what, int nBase, int nFrac, const T* sharedEmb, bool keep);
  // forward() when keep, else evaluate().
  void pass(const T* sa, const T* tauHat, int nBase, int nFrac, T* out, bool keep);
  void baseForward(const T* sa, int nBase);
  // The per-fraction layers of evaluate() over the base rows in h_.
  void evaluateTiles(const T* tauHat, T* out);
  // The per-fraction layers over rows [r0, r0 + n) of the pass (whole base rows), their
  // activations stored from row s0 of the workspace.
  // The embedding and its merge with h (keep: store the embedding for the backward).
  void embedTile(const T* tauHat, int r0, int n, int s0, bool keep);
  // The merge with a shared precomputed embedding (forwardWithEmbedding).
  void mergeShared(int r0, int n, int s0);
  // The merge product and the head.
  void headTile(int r0, int n, int s0, T* out);
  // Whether a tile of `rows` rows runs the merge product in bf16 (from mergedBf16_) or in f32
  // (from merged_): tiles of one pass may differ (a short last tile runs in f32).
  bool mergeInBf16(int rows);
  void backwardTile(int r0, int n, const T* dOut, bool paramGrad);
  template <class F>
  void forEachTile(F f) const;

  int obsDim_, inputDim_, hidden_, embedDim_, maxBase_, maxRows_;
  int tileRows_ = 0;
  nn::ParamSet<T> params_;
  nn::Linear<T> baseLinear_;
  nn::SplitInputLinear<T> baseSplit_;  // baseLinear_ on (state, repeated actions) rows
  nn::LayerNorm<T> baseNorm_;
  nn::TauEmbedding<T> tau_;
  nn::Linear<T> mergeLinear_;
  nn::LayerNorm<T> mergeNorm_;
  nn::Linear<T> out_;
  nn::NormHead<T> head_;         // mergeNorm_ and out_ in one pass
  nn::EmbeddingMerge<T> merge_;  // tau_'s norm and the merge with h in one pass

  // Workspace, sized once. Base rows: sa, xhat, rstd, h, dh. Value rows: cos_ to headRstd_ (kept
  // for the backward), merged in f32 or (bfloat16 products) as the merge product's bf16 input.
  // The backward's gradients of one tile, sized for the largest: dG_ (in bf16, dGBf16_) into the
  // merge product, dMerged_ out of it.
  AlignedVector<T> sa_, baseXhat_, baseRstd_, h_, dh_;
  AlignedVector<T> cos_, tauXhat_, tauRstd_, emb_, merged_, headXhat_, headRstd_;
  AlignedVector<uint16_t> mergedBf16_, dGBf16_;
  AlignedVector<T> dG_, dMerged_;
  int nBase_ = 0, nFrac_ = 0;
  const T* embUsed_ = nullptr;  // the embedding of the last forward: emb_ or a shared one
  bool sharedEmbedding_ = false;
  bool kept_ = false;  // the last pass kept its activations for backward()
};

}  // namespace rl
}  // namespace e2dc
