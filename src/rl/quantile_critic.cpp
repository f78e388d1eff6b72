#include "e2dc/rl/quantile_critic.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace e2dc {
namespace rl {

template <class T>
QuantileCritic<T>::QuantileCritic(int obsDim, int actDim, int hidden, int embedDim, int maxBase,
                                  int maxRows)
    : obsDim_(obsDim),
      inputDim_(obsDim + actDim),
      hidden_(hidden),
      embedDim_(embedDim),
      maxBase_(maxBase),
      maxRows_(maxRows),
      tileRows_(defaultTileRows(hidden)),
      baseLinear_(&params_, "base.linear", obsDim + actDim, hidden),
      baseSplit_(&params_, &baseLinear_, obsDim, maxBase),
      baseNorm_(&params_, "base.norm", hidden, nn::Activation::kReLU),
      tau_(&params_, "tau", embedDim, hidden),
      mergeLinear_(&params_, "merge.linear", hidden, hidden),
      mergeNorm_(&params_, "merge.norm", hidden, nn::Activation::kReLU),
      out_(&params_, "out", hidden, 1),
      head_(&mergeNorm_, &out_),
      merge_(&tau_.norm()) {
  params_.finalize();
  const size_t B = maxBase, R = maxRows, H = hidden;
  sa_.resize(B * inputDim_);
  baseXhat_.resize(B * H);
  baseRstd_.resize(B);
  h_.resize(B * H);
  dh_.resize(B * H);
  cos_.resize(R * embedDim);
  tauXhat_.resize(R * H);
  tauRstd_.resize(R);
  emb_.resize(R * H);
  merged_.resize(R * H);
  if constexpr (std::is_same_v<T, float>) mergedBf16_.resize(R * H), dGBf16_.resize(R * H);
  headXhat_.resize(R * H);
  headRstd_.resize(R);
  // A tile can hold every row (one pass, or one base row with all maxRows fractions).
  dG_.resize(R * H);
  dMerged_.resize(R * H);
  baseLinear_.prepare(maxBase);
  prepareTiles();
}

template <class T>
int QuantileCritic<T>::tileBase(int nFrac) const {
  if (tileRows_ <= 0) return maxBase_;
  return std::max(1, tileRows_ / std::max(1, nFrac));
}

template <class T>
void QuantileCritic<T>::setTileRows(int rows) {
  tileRows_ = std::max(0, rows);
  prepareTiles();
}

// The oneDNN products for the row counts this critic runs: a full tile and the last, shorter one
// of a pass over all base rows, and one base row's fractions (a single decision, the actor's
// precomputed embedding).
template <class T>
void QuantileCritic<T>::prepareTiles() {
  const int perBase = std::max(1, maxRows_ / std::max(1, maxBase_));
  const int tb = std::min(tileBase(perBase), maxBase_);
  std::vector<int> rows = {tb * perBase, perBase};
  if (maxBase_ % tb) rows.push_back((maxBase_ % tb) * perBase);
  if (tileRows_ <= 0) rows.push_back(maxRows_);
  for (int r : rows) {
    tau_.prepare(r);
    mergeLinear_.prepare(r);
  }
}

template <class T>
void QuantileCritic<T>::init(Rng& rng) {
  baseLinear_.initDefault(rng);
  baseNorm_.init();
  tau_.init(rng);
  mergeLinear_.initDefault(rng);
  mergeNorm_.init();
  out_.initDefault(rng);
}

template <class T>
template <class F>
void QuantileCritic<T>::forEachTile(F f) const {
  const int tb = tileBase(nFrac_);
  for (int b0 = 0; b0 < nBase_; b0 += tb) {
    const int nb = std::min(tb, nBase_ - b0);
    f(b0 * nFrac_, nb * nFrac_);
  }
}

template <class T>
void QuantileCritic<T>::baseForward(const T* sa, int nBase) {
  std::copy(sa, sa + static_cast<size_t>(nBase) * inputDim_, sa_.data());
  baseLinear_.forward(sa_.data(), nBase, baseXhat_.data());
  baseNorm_.forward(baseXhat_.data(), baseRstd_.data(), nBase, h_.data());
}

template <class T>
void QuantileCritic<T>::forward(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) {
  pass(sa, tauHat, nBase, nFrac, out, true);
}

template <class T>
void QuantileCritic<T>::evaluate(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) {
  pass(sa, tauHat, nBase, nFrac, out, false);
}

template <class T>
void QuantileCritic<T>::startPass(const char* what, int nBase, int nFrac, const T* sharedEmb,
                                  bool keep) {
  if (nBase > maxBase_ || nBase * nFrac > maxRows_ || nBase < 1 || nFrac < 1)
    throw std::out_of_range(std::string("QuantileCritic::") + what + ": rows exceed the workspace");
  nBase_ = nBase;
  nFrac_ = nFrac;
  sharedEmbedding_ = sharedEmb != nullptr;
  embUsed_ = sharedEmb ? sharedEmb : emb_.data();
  kept_ = keep;
}

template <class T>
void QuantileCritic<T>::pass(const T* sa, const T* tauHat, int nBase, int nFrac, T* out,
                             bool keep) {
  startPass("forward", nBase, nFrac, nullptr, keep);
  baseForward(sa, nBase);
  if (!keep) return evaluateTiles(tauHat, out);
  forEachTile([&](int r0, int n) {
    embedTile(tauHat, r0, n, r0, true);
    headTile(r0, n, r0, out);
  });
}

// Without a backward to come, every tile reuses the first tile's rows: they stay in cache.
template <class T>
void QuantileCritic<T>::evaluateTiles(const T* tauHat, T* out) {
  forEachTile([&](int r0, int n) {
    embedTile(tauHat, r0, n, 0, false);
    headTile(r0, n, 0, out);
  });
}

template <class T>
void QuantileCritic<T>::prepareRepeated(int nObs, int repeats) {
  baseSplit_.prepare(nObs, repeats);
}

template <class T>
void QuantileCritic<T>::evaluateRepeated(const T* obs, const T* act, int nObs, int repeats,
                                         const T* tauHat, int nFrac, T* out) {
  if (repeats < 1) throw std::out_of_range("QuantileCritic::evaluateRepeated: repeats < 1");
  const int nBase = nObs * repeats;
  startPass("evaluateRepeated", nBase, nFrac, nullptr, false);
  baseSplit_.forward(obs, act, nObs, repeats, baseXhat_.data());
  baseNorm_.forward(baseXhat_.data(), baseRstd_.data(), nBase, h_.data());
  evaluateTiles(tauHat, out);
}

template <class T>
void QuantileCritic<T>::embedFractions(const T* tauHat, int n, T* emb) {
  if (n > maxRows_) throw std::out_of_range("QuantileCritic::embedFractions: too many fractions");
  typename nn::TauEmbedding<T>::Buffers tb{cos_.data(), tauXhat_.data(), tauRstd_.data(), emb};
  tau_.forward(tauHat, n, tb);
}

template <class T>
void QuantileCritic<T>::forwardWithEmbedding(const T* sa, const T* emb, int nBase, int nFrac,
                                             T* out) {
  if (!emb) throw std::invalid_argument("QuantileCritic::forwardWithEmbedding: no embedding");
  startPass("forwardWithEmbedding", nBase, nFrac, emb, true);
  baseForward(sa, nBase);
  forEachTile([&](int r0, int n) {
    mergeShared(r0, n, r0);
    headTile(r0, n, r0, out);
  });
}

template <class T>
bool QuantileCritic<T>::mergeInBf16(int rows) {
  return mergeLinear_.bf16Input(rows) != nullptr;
}

template <class T>
void QuantileCritic<T>::embedTile(const T* tauHat, int r0, int n, int s0, bool keep) {
  const size_t s = s0, H = hidden_;
  T* cos = cos_.data() + s * embedDim_;
  T* x = tauXhat_.data() + s * H;
  tau_.projectFeatures(tauHat + r0, n, cos, x);
  // In bfloat16 the merge goes straight into the product's bf16 input; without a backward to
  // come, the embedding itself is not stored.
  const bool bf16 = mergeInBf16(n);
  merge_.forward(x, tauRstd_.data() + s, n, r0, nFrac_, h_.data(),
                 keep ? emb_.data() + s * H : nullptr, bf16 ? nullptr : merged_.data() + s * H,
                 bf16 ? mergedBf16_.data() + s * H : nullptr);
}

template <class T>
void QuantileCritic<T>::mergeShared(int r0, int n, int s0) {
  const int H = hidden_, nFrac = nFrac_;
  const T* emb = embUsed_;
  const T* h = h_.data();
  const size_t off = static_cast<size_t>(s0) * H;
  uint16_t* mergedBf16 = mergeInBf16(n) ? mergedBf16_.data() + off : nullptr;
  T* merged = merged_.data() + off;
#pragma omp parallel for schedule(static) if (n >= 512)
  for (int i = 0; i < n; ++i) {
    const int r = r0 + i;  // the row of the pass; i, its row in this tile's storage
    const T* e = emb + static_cast<size_t>(r % nFrac) * H;
    const T* hb = h + static_cast<size_t>(r / nFrac) * H;
    if (mergedBf16) {
      uint16_t* m = mergedBf16 + static_cast<size_t>(i) * H;
      for (int k = 0; k < H; ++k) m[k] = nn::toBfloat16(static_cast<float>(e[k] * hb[k]));
    } else {
      T* m = merged + static_cast<size_t>(i) * H;
      for (int k = 0; k < H; ++k) m[k] = e[k] * hb[k];
    }
  }
}

template <class T>
void QuantileCritic<T>::headTile(int r0, int n, int s0, T* out) {
  const size_t off = static_cast<size_t>(s0) * hidden_;
  if (mergeInBf16(n)) {
    mergeLinear_.forwardFromBf16(mergedBf16_.data() + off, n, headXhat_.data() + off, r0 == 0);
  } else {
    mergeLinear_.forward(merged_.data() + off, n, headXhat_.data() + off);
  }
  head_.forward(headXhat_.data() + off, headRstd_.data() + s0, n, out + r0);
}

template <class T>
void QuantileCritic<T>::backwardTile(int r0, int n, const T* dOut, bool paramGrad) {
  const int H = hidden_;
  const size_t off = static_cast<size_t>(r0) * H;
  T* dG = dG_.data();
  T* dm = dMerged_.data();
  // The head's pass writes the merge product's output gradient (in bf16 straight into that
  // product's operand) and sums the product's bias gradient.
  T* mergeBias = paramGrad ? mergeLinear_.biasGrad() : nullptr;
  const T* xhat = headXhat_.data() + off;
  const T* rstd = headRstd_.data() + r0;
  if (mergeInBf16(n)) {
    uint16_t* dGb = dGBf16_.data();
    head_.backward(xhat, rstd, dOut + r0, n, paramGrad, nullptr, dGb, mergeBias);
    mergeLinear_.backwardFromBf16Grad(mergedBf16_.data() + off, dGb, n, dm, paramGrad, r0 == 0);
  } else {
    head_.backward(xhat, rstd, dOut + r0, n, paramGrad, dG, nullptr, mergeBias);
    mergeLinear_.backwardNoBias(merged_.data() + off, dG, n, dm, paramGrad);
  }
  // dh sums dm * e over each base row's fractions; with parameter gradients, dm goes on through
  // the embedding's sigmoid and norm, and its bias gradient is summed on the way.
  const T* emb = sharedEmbedding_ ? embUsed_ : emb_.data() + off;
  merge_.backward(tauXhat_.data() + off, tauRstd_.data() + r0, emb, sharedEmbedding_, dm, n, r0,
                  nFrac_, h_.data(), dh_.data(), paramGrad,
                  paramGrad ? tau_.linear().biasGrad() : nullptr);
  if (paramGrad)
    tau_.linear().backwardNoBias(cos_.data() + static_cast<size_t>(r0) * embedDim_, dm, n, nullptr,
                                 true);
}

template <class T>
void QuantileCritic<T>::backward(const T* dOut, bool paramGrad, T* dSa) {
  if (!paramGrad && !dSa) return;
  if (!kept_) throw std::logic_error("QuantileCritic::backward: evaluate() keeps no activations");
  if (sharedEmbedding_ && paramGrad)
    throw std::logic_error("QuantileCritic::backward: parameter gradients need forward()");
  forEachTile([&](int r0, int n) { backwardTile(r0, n, dOut, paramGrad); });
  baseNorm_.backward(baseXhat_.data(), baseRstd_.data(), h_.data(), dh_.data(), nBase_, paramGrad);
  baseLinear_.backward(sa_.data(), dh_.data(), nBase_, dSa, paramGrad);
}

template class QuantileCritic<float>;
template class QuantileCritic<double>;

}  // namespace rl
}  // namespace e2dc
