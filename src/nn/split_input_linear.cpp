#include "e2dc/nn/split_input_linear.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace e2dc {
namespace nn {

template <class T>
SplitInputLinear<T>::SplitInputLinear(const ParamSet<T>* owner, const Linear<T>* layer,
                                      int prefixDim, int maxPrefixRows)
    : owner_(owner),
      layer_(layer),
      prefixDim_(prefixDim),
      suffixDim_(layer->in() - prefixDim),
      out_(layer->out()),
      maxPrefixRows_(maxPrefixRows),
      prefix_(&params_, "prefix", prefixDim, layer->out()),
      suffix_(&params_, "suffix", std::max(1, layer->in() - prefixDim), layer->out()) {
  if (prefixDim <= 0 || prefixDim >= layer->in())
    throw std::invalid_argument("SplitInputLinear: prefix of " + std::to_string(prefixDim) +
                                " columns in an input of " + std::to_string(layer->in()));
  params_.finalize();
  prefixOut_.resize(static_cast<size_t>(maxPrefixRows) * out_);
}

template <class T>
void SplitInputLinear<T>::prepare(int rows, int repeats) {
  params_.setPrecision(owner_->precision());
  prefix_.prepare(rows);
  suffix_.prepare(rows * repeats);
}

template <class T>
void SplitInputLinear<T>::splitWeights() {
  const int in = layer_->in();
  const T* w = layer_->weight();
  T* wp = prefix_.weight();
  T* ws = suffix_.weight();
  for (int o = 0; o < out_; ++o) {
    const T* row = w + static_cast<size_t>(o) * in;
    std::copy(row, row + prefixDim_, wp + static_cast<size_t>(o) * prefixDim_);
    std::copy(row + prefixDim_, row + in, ws + static_cast<size_t>(o) * suffixDim_);
  }
  std::copy(layer_->bias(), layer_->bias() + out_, prefix_.bias());
}

template <class T>
void SplitInputLinear<T>::forward(const T* prefix, const T* suffix, int rows, int repeats, T* y) {
  if (rows < 1 || repeats < 1 || rows > maxPrefixRows_)
    throw std::out_of_range("SplitInputLinear::forward: " + std::to_string(rows) +
                            " prefix rows x " + std::to_string(repeats) + " for a workspace of " +
                            std::to_string(maxPrefixRows_));
  params_.setPrecision(owner_->precision());
  splitWeights();
  prefix_.forward(prefix, rows, prefixOut_.data());
  suffix_.forward(suffix, rows * repeats, y);
  const int H = out_;
  for (int r = 0; r < rows; ++r) {
    const T* p = prefixOut_.data() + static_cast<size_t>(r) * H;
    for (int k = 0; k < repeats; ++k) {
      T* yr = y + (static_cast<size_t>(r) * repeats + k) * H;
      for (int i = 0; i < H; ++i) yr[i] = p[i] + yr[i];
    }
  }
}

template class SplitInputLinear<float>;
template class SplitInputLinear<double>;

}  // namespace nn
}  // namespace e2dc
