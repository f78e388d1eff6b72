// A Linear layer's forward on inputs whose leading columns repeat: row r*repeats + k of the input
// is [prefix_r, suffix_(r*repeats+k)], as in a target critic's (next state, next action k) rows.
// The prefix's product runs once per prefix row instead of once per input row:
//   y_(r*repeats+k) = prefix_r W_p^T + suffix_(r*repeats+k) W_s^T + b, with W = [W_p | W_s].
// Same values as layer.forward() on the concatenated rows, to the rounding of two sums instead of
// one (and in bfloat16 each operand rounded as there). Reads the layer's weights at each call; owns
// the split copies and a workspace for up to maxPrefixRows prefix rows.
#pragma once

#include "e2dc/nn/linear.h"
#include "e2dc/nn/param_set.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace nn {

template <class T>
class SplitInputLinear {
 public:
  // layer: owned by `owner` (whose precision the products follow); its input splits after
  // prefixDim columns (0 < prefixDim < layer.in()).
  SplitInputLinear(const ParamSet<T>* owner, const Linear<T>* layer, int prefixDim,
                   int maxPrefixRows);
  SplitInputLinear(const SplitInputLinear&) = delete;
  SplitInputLinear& operator=(const SplitInputLinear&) = delete;

  int prefixDim() const { return prefixDim_; }
  int suffixDim() const { return suffixDim_; }

  // Creates the products for `rows` prefix rows of `repeats` rows each (allocates), so that
  // forward() with those counts allocates nothing.
  void prepare(int rows, int repeats);
  // y ((rows*repeats) x out) for prefix (rows x prefixDim) and suffix ((rows*repeats) x suffixDim).
  void forward(const T* prefix, const T* suffix, int rows, int repeats, T* y);

 private:
  void splitWeights();

  const ParamSet<T>* owner_;
  const Linear<T>* layer_;
  int prefixDim_, suffixDim_, out_, maxPrefixRows_;
  ParamSet<T> params_;
  Linear<T> prefix_, suffix_;  // suffix_'s bias stays 0: the layer's bias goes with the prefix
  AlignedVector<T> prefixOut_;
};

}  // namespace nn
}  // namespace e2dc
