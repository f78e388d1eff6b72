// A network's parameters and their gradients, each in one contiguous buffer. Adam, soft target
// updates, weight snapshots and checkpoints all work on these flat buffers; the layout (name and
// shape of each tensor, in order) says what each slice means.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "e2dc/nn/matmul.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace nn {

struct TensorInfo {
  std::string name;  // e.g. "base.linear.weight"
  int rows = 0;      // a weight is (out x in), a bias or LayerNorm vector is (1 x n)
  int cols = 0;
  size_t offset = 0;  // first element in the flat buffer
  size_t size() const { return static_cast<size_t>(rows) * cols; }
  bool operator==(const TensorInfo& o) const {
    return name == o.name && rows == o.rows && cols == o.cols && offset == o.offset;
  }
};

template <class T>
class ParamSet {
 public:
  ParamSet() = default;
  ParamSet(const ParamSet&) = delete;
  ParamSet& operator=(const ParamSet&) = delete;

  // Declares a tensor; returns its offset. Only before finalize().
  size_t add(const std::string& name, int rows, int cols);
  // Allocates value and gradient buffers (zeroed).
  void finalize();

  bool finalized() const { return finalized_; }
  size_t size() const { return size_; }
  const std::vector<TensorInfo>& layout() const { return layout_; }

  T* value() { return value_.data(); }
  const T* value() const { return value_.data(); }
  T* grad() { return grad_.data(); }
  const T* grad() const { return grad_.data(); }
  T* value(size_t offset) { return value_.data() + offset; }
  const T* value(size_t offset) const { return value_.data() + offset; }
  T* grad(size_t offset) { return grad_.data() + offset; }

  void zeroGrad();
  // Copies values from a set with the same layout.
  void copyFrom(const ParamSet& other);
  // value <- (1 - tau) * value + tau * other.value (Polyak averaging for target networks).
  void softUpdateFrom(const ParamSet& other, T tau);
  bool sameLayout(const ParamSet& other) const { return layout_ == other.layout_; }
  bool allFinite() const;

  // The precision of this network's large float products (nn::Linear on oneDNN): bfloat16 feeds
  // them bf16 copies of their operands; the values, gradients and everything else stay as they are.
  Precision precision() const { return precision_; }
  void setPrecision(Precision p) { precision_ = p; }

 private:
  std::vector<TensorInfo> layout_;
  AlignedVector<T> value_, grad_;
  size_t size_ = 0;
  bool finalized_ = false;
  Precision precision_ = Precision::kFloat;
};

}  // namespace nn
}  // namespace e2dc
