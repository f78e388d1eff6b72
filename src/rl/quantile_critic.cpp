#include "e2dc/rl/quantile_critic.h"

#include <algorithm>
#include <stdexcept>

namespace e2dc {
namespace rl {

template <class T>
QuantileCritic<T>::QuantileCritic(int obsDim, int actDim, int hidden, int embedDim, int maxBase,
                                  int maxRows)
    : inputDim_(obsDim + actDim),
      hidden_(hidden),
      embedDim_(embedDim),
      maxBase_(maxBase),
      maxRows_(maxRows),
      baseLinear_(&params_, "base.linear", obsDim + actDim, hidden),
      baseNorm_(&params_, "base.norm", hidden, nn::Activation::kReLU),
      tau_(&params_, "tau", embedDim, hidden),
      mergeLinear_(&params_, "merge.linear", hidden, hidden),
      mergeNorm_(&params_, "merge.norm", hidden, nn::Activation::kReLU),
      out_(&params_, "out", hidden, 1) {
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
  headXhat_.resize(R * H);
  headRstd_.resize(R);
  g_.resize(R * H);
  dG_.resize(R * H);
  dMerged_.resize(R * H);
  // The oneDNN products for the row counts this critic runs: all base rows, and one base row's
  // fractions (a single decision, the actor's precomputed embedding).
  const int perBase = std::max(1, maxRows / std::max(1, maxBase));
  baseLinear_.prepare(maxBase);
  for (int rows : {maxRows, perBase}) {
    tau_.prepare(rows);
    mergeLinear_.prepare(rows);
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
void QuantileCritic<T>::forward(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) {
  const int rows = nBase * nFrac;
  if (nBase > maxBase_ || rows > maxRows_ || nBase < 1 || nFrac < 1)
    throw std::out_of_range("QuantileCritic::forward: rows exceed the workspace");
  nBase_ = nBase;
  nFrac_ = nFrac;
  sharedEmbedding_ = false;
  std::copy(sa, sa + static_cast<size_t>(nBase) * inputDim_, sa_.data());
  baseLinear_.forward(sa_.data(), nBase, baseXhat_.data());
  baseNorm_.forward(baseXhat_.data(), baseRstd_.data(), nBase, h_.data());
  typename nn::TauEmbedding<T>::Buffers tb{cos_.data(), tauXhat_.data(), tauRstd_.data(),
                                           emb_.data()};
  tau_.forward(tauHat, rows, tb);
  head(nBase, nFrac, emb_.data(), out);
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
  const int rows = nBase * nFrac;
  if (nBase > maxBase_ || rows > maxRows_ || nBase < 1 || nFrac < 1)
    throw std::out_of_range("QuantileCritic::forwardWithEmbedding: rows exceed the workspace");
  nBase_ = nBase;
  nFrac_ = nFrac;
  sharedEmbedding_ = true;
  std::copy(sa, sa + static_cast<size_t>(nBase) * inputDim_, sa_.data());
  baseLinear_.forward(sa_.data(), nBase, baseXhat_.data());
  baseNorm_.forward(baseXhat_.data(), baseRstd_.data(), nBase, h_.data());
  head(nBase, nFrac, emb, out);
}

template <class T>
void QuantileCritic<T>::head(int nBase, int nFrac, const T* emb, T* out) {
  const int H = hidden_;
  const int rows = nBase * nFrac;
  const bool shared = sharedEmbedding_;
  T* merged = merged_.data();
  const T* h = h_.data();
  // In bfloat16 the merge goes straight into the product's bf16 input: one pass fewer.
  uint16_t* mergedBf16 = mergeLinear_.bf16Input(rows);
#pragma omp parallel for schedule(static) if (rows >= 1024)
  for (int r = 0; r < rows; ++r) {
    const int b = r / nFrac;
    const T* e = emb + static_cast<size_t>(shared ? r % nFrac : r) * H;
    const T* hb = h + static_cast<size_t>(b) * H;
    if (mergedBf16) {
      uint16_t* m = mergedBf16 + static_cast<size_t>(r) * H;
      for (int i = 0; i < H; ++i) m[i] = nn::toBfloat16(static_cast<float>(e[i] * hb[i]));
    } else {
      T* m = merged + static_cast<size_t>(r) * H;
      for (int i = 0; i < H; ++i) m[i] = e[i] * hb[i];
    }
  }
  if (mergedBf16) {
    mergeLinear_.forwardBf16(merged, rows, headXhat_.data());
  } else {
    mergeLinear_.forward(merged, rows, headXhat_.data());
  }
  mergeNorm_.forward(headXhat_.data(), headRstd_.data(), rows, g_.data());
  out_.forward(g_.data(), rows, out);
}

template <class T>
void QuantileCritic<T>::backward(const T* dOut, bool paramGrad, T* dSa) {
  if (!paramGrad && !dSa) return;
  if (sharedEmbedding_ && paramGrad)
    throw std::logic_error("QuantileCritic::backward: parameter gradients need forward()");
  const int H = hidden_, nBase = nBase_, nFrac = nFrac_;
  const int rows = nBase * nFrac;
  out_.backward(g_.data(), dOut, rows, dG_.data(), paramGrad);
  mergeNorm_.backward(headXhat_.data(), headRstd_.data(), g_.data(), dG_.data(), rows, paramGrad);
  mergeLinear_.backward(merged_.data(), dG_.data(), rows, dMerged_.data(), paramGrad);
  // Split the merge's gradient: dh sums over each row's fractions, de = dm * h.
  const T* emb = emb_.data();
  const T* h = h_.data();
  T* dm = dMerged_.data();
  T* dh = dh_.data();
#pragma omp parallel for schedule(static) if (nBase >= 16)
  for (int b = 0; b < nBase; ++b) {
    T* dhb = dh + static_cast<size_t>(b) * H;
    const T* hb = h + static_cast<size_t>(b) * H;
    std::fill(dhb, dhb + H, T(0));
    for (int f = 0; f < nFrac; ++f) {
      const size_t r = static_cast<size_t>(b) * nFrac + f;
      T* d = dm + r * H;
      const T* e = emb + r * H;
      for (int i = 0; i < H; ++i) {
        dhb[i] += d[i] * e[i];
        d[i] *= hb[i];
      }
    }
  }
  if (paramGrad) {
    typename nn::TauEmbedding<T>::Buffers tb{cos_.data(), tauXhat_.data(), tauRstd_.data(),
                                             emb_.data()};
    tau_.backward(tb, dm, rows);
  }
  baseNorm_.backward(baseXhat_.data(), baseRstd_.data(), h_.data(), dh, nBase, paramGrad);
  baseLinear_.backward(sa_.data(), dh, nBase, dSa, paramGrad);
}

template class QuantileCritic<float>;
template class QuantileCritic<double>;

}  // namespace rl
}  // namespace e2dc
