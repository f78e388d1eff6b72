// The IQN merge of the quantile critic, fused with the tau embedding's last layers:
//   e = Sigmoid(LayerNorm(x)),   m = e * h[base]   (h broadcast over a base row's fractions)
// over rows that come nFrac to a base row. One pass forward writes the embedding only when the
// backward needs it, and the merge straight into the next product's operand (f32 or bf16); one
// pass backward takes the merge's gradient to h's (summed over the fractions) and, when the
// parameters need gradients, on through the sigmoid and the norm to the gradient of x, with the
// bias gradient of the product that made x summed on the way. The norm owns its parameters.
#pragma once

#include <cstdint>

#include "e2dc/nn/layer_norm.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace nn {

template <class T>
class EmbeddingMerge {
 public:
  EmbeddingMerge() = default;
  // norm: H wide with a Sigmoid; it must outlive this.
  explicit EmbeddingMerge(LayerNorm<T>* norm);

  // Rows [r0, r0 + rows) of a pass, whole base rows; x, rstd, e and m point at the first of
  // them. x (rows x H) is normalised in place (xhat); rstd (rows); e (rows x H) receives the
  // embedding unless null; m (rows x H) the merge, in f32, or in bf16 into mBf16 when m is null.
  void forward(T* x, T* rstd, int rows, int r0, int nFrac, const T* h, T* e, T* m,
               uint16_t* mBf16) const;

  // The same rows with dm (rows x H), the merge's gradient, which is consumed: sets dh (one row
  // of H per base row, from base r0 / nFrac) to the sum over its fractions of dm * e. When
  // paramGrad, dm is overwritten with the gradient of x, its colsum added to prevBias, and the
  // norm's parameter gradients accumulated; xhat and rstd are forward()'s. With sharedE, e holds
  // nFrac rows that every base row shares (then paramGrad must be false).
  void backward(const T* xhat, const T* rstd, const T* e, bool sharedE, T* dm, int rows, int r0,
                int nFrac, const T* h, T* dh, bool paramGrad, T* prevBias);

 private:
  LayerNorm<T>* norm_ = nullptr;
  int dim_ = 0;
  int maxThreads_ = 1;
  // Per thread, sized once: dgamma, dbeta and colsum(dx) sums; the embedding rows of a group
  // when e is not kept.
  AlignedVector<T> partial_;
  mutable AlignedVector<T> scratch_;
};

}  // namespace nn
}  // namespace e2dc
