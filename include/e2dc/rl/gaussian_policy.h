// The tanh-squashed Gaussian policy: MLP obs -> H -> H (ReLU), heads for mean and log_std
// (clamped to [-20, 2]); z = mu + sigma * eps, a = tanh(z),
//   log pi(a|s) = sum_d [log N(z_d; mu_d, sigma_d) - log(1 - tanh(z_d)^2 + 1e-6)].
// The deterministic action is tanh(mu). Owns a workspace for up to maxRows states.
#pragma once

#include <vector>

#include "e2dc/nn/linear.h"
#include "e2dc/util/aligned_vector.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace rl {

template <class T>
class GaussianPolicy {
 public:
  static constexpr double kLogStdMin = -20.0;
  static constexpr double kLogStdMax = 2.0;

  GaussianPolicy(int obsDim, int actDim, int hidden, int maxRows);

  nn::ParamSet<T>& params() { return params_; }
  const nn::ParamSet<T>& params() const { return params_; }
  int obsDim() const { return obsDim_; }
  int actDim() const { return actDim_; }
  int maxRows() const { return maxRows_; }

  // The reference's init: hidden layers fan-in uniform with biases 0.1, heads U(+-1e-3).
  void init(Rng& rng);

  // Reparameterised sample for obs (rows x obsDim) and noise eps (rows x actDim): writes action
  // (rows x actDim) and logProb (rows). Keeps what backward() needs.
  void sample(const T* obs, const T* eps, int rows, T* action, T* logProb);
  // sample() for each of `rows` states `repeats` times (the target's K next actions): eps, action
  // ((rows*repeats) x actDim) and logProb (rows*repeats) in (state, repeat) order. The trunk runs
  // once per state; nothing is kept, so no backward() may follow.
  void sampleRepeated(const T* obs, const T* eps, int rows, int repeats, T* action, T* logProb);
  // tanh(mu) (rows x actDim).
  void deterministic(const T* obs, int rows, T* action);
  // Backward through the last sample(): accumulates into params().grad() the gradient of a loss
  // with dL/daction (rows x actDim) and dL/dlogProb (rows; null for none).
  void backward(const T* dAction, const T* dLogProb, int rows);

 private:
  void trunk(const T* obs, int rows);
  // From the trunk's mu_ and logStd_raw_ (rows x actDim): z = mu + sigma eps and a = tanh(z)
  // ((rows*repeats) x actDim; a may be z) and log pi (rows*repeats), the transcendental functions
  // vectorised over all entries (Eigen's); keeps the clamped log_std and sigma (rows x actDim).
  void squash(const T* eps, int rows, int repeats, T* z, T* a, T* logProb);
  // Entries of the log(1 - a^2 + 1e-6) terms per block of squash().
  static constexpr int kTermBlock = 1024;

  int obsDim_, actDim_, hidden_, maxRows_;
  nn::ParamSet<T> params_;
  nn::Linear<T> l1_, l2_, mean_, logStd_;
  AlignedVector<T> obs_, h1_, h2_, mu_, logStd_raw_, ls_, sigma_, z_, a_, eps_, term_;
  AlignedVector<T> dH1_, dH2_, dMu_, dLogStd_;
  int rows_ = 0;
};

}  // namespace rl
}  // namespace e2dc
