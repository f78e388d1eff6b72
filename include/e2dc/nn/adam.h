// Adam on a flat parameter buffer, with PyTorch's update:
//   m <- b1 m + (1-b1) g;  v <- b2 v + (1-b2) g^2;
//   p <- p - (lr / (1 - b1^t)) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace nn {

struct AdamConfig {
  double lr = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

template <class T>
class Adam {
 public:
  Adam() = default;
  Adam(size_t size, AdamConfig config) : config_(config), m_(size, T(0)), v_(size, T(0)) {}

  void step(T* params, const T* grads);

  const AdamConfig& config() const { return config_; }
  void setLearningRate(double lr) { config_.lr = lr; }
  int64_t steps() const { return t_; }
  size_t size() const { return m_.size(); }
  // Moments, for checkpoints.
  AlignedVector<T>& m() { return m_; }
  AlignedVector<T>& v() { return v_; }
  const AlignedVector<T>& m() const { return m_; }
  const AlignedVector<T>& v() const { return v_; }
  void setSteps(int64_t t) { t_ = t; }

 private:
  AdamConfig config_;
  AlignedVector<T> m_, v_;
  int64_t t_ = 0;
};

}  // namespace nn
}  // namespace e2dc
