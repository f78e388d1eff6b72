#include "e2dc/rl/gaussian_policy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

#include "e2dc/nn/activations.h"

namespace e2dc {
namespace rl {

template <class T>
GaussianPolicy<T>::GaussianPolicy(int obsDim, int actDim, int hidden, int maxRows)
    : obsDim_(obsDim),
      actDim_(actDim),
      hidden_(hidden),
      maxRows_(maxRows),
      l1_(&params_, "l1", obsDim, hidden),
      l2_(&params_, "l2", hidden, hidden),
      mean_(&params_, "mean", hidden, actDim),
      logStd_(&params_, "log_std", hidden, actDim) {
  params_.finalize();
  const size_t R = maxRows, H = hidden, A = actDim;
  obs_.resize(R * obsDim);
  h1_.resize(R * H);
  h2_.resize(R * H);
  mu_.resize(R * A);
  logStd_raw_.resize(R * A);
  ls_.resize(R * A);
  sigma_.resize(R * A);
  term_.resize(std::max<size_t>(kTermBlock, A));
  z_.resize(R * A);
  a_.resize(R * A);
  eps_.resize(R * A);
  dH1_.resize(R * H);
  dH2_.resize(R * H);
  dMu_.resize(R * A);
  dLogStd_.resize(R * A);
}

template <class T>
void GaussianPolicy<T>::init(Rng& rng) {
  // Both hidden layers U(+-1/sqrt(hidden)) whatever obs_dim is (rlkit's fanin_init).
  l1_.initRlkitHidden(rng);
  l2_.initRlkitHidden(rng);
  mean_.initUniform(rng, 1e-3, 1e-3);
  logStd_.initUniform(rng, 1e-3, 1e-3);
}

template <class T>
void GaussianPolicy<T>::trunk(const T* obs, int rows) {
  if (rows > maxRows_ || rows < 1)
    throw std::out_of_range("GaussianPolicy: rows exceed the workspace");
  rows_ = rows;
  const size_t nh = static_cast<size_t>(rows) * hidden_;
  std::copy(obs, obs + static_cast<size_t>(rows) * obsDim_, obs_.data());
  l1_.forward(obs_.data(), rows, h1_.data());
  nn::activationForward(nn::Activation::kReLU, h1_.data(), nh, h1_.data());
  l2_.forward(h1_.data(), rows, h2_.data());
  nn::activationForward(nn::Activation::kReLU, h2_.data(), nh, h2_.data());
  mean_.forward(h2_.data(), rows, mu_.data());
}

template <class T>
void GaussianPolicy<T>::squash(const T* eps, int rows, int repeats, T* z, T* a, T* logProb) {
  const int A = actDim_;
  const size_t nA = static_cast<size_t>(rows) * A, n = nA * repeats;
  using Array = Eigen::Array<T, Eigen::Dynamic, 1>;
  using Map = Eigen::Map<Array>;
  Map ls(ls_.data(), nA), sigma(sigma_.data(), nA);
  // std::clamp keeps a NaN, so that a broken network shows in its outputs.
  for (size_t i = 0; i < nA; ++i) ls_[i] = std::clamp(logStd_raw_[i], T(kLogStdMin), T(kLogStdMax));
  sigma = ls.exp();
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < repeats; ++k) {
      const size_t i = static_cast<size_t>(r) * A, j = (static_cast<size_t>(r) * repeats + k) * A;
      for (int d = 0; d < A; ++d) z[j + d] = mu_[i + d] + sigma_[i + d] * eps[j + d];
    }
  Map(a, n) = Map(z, n).tanh();
  // log(1 - a^2 + 1e-6) block by block of whole samples; log pi sums each sample's terms in order.
  const T halfLog2Pi = static_cast<T>(0.91893853320467274178);
  const size_t block = std::max<size_t>(1, term_.size() / A) * A;
  for (size_t j0 = 0; j0 < n; j0 += block) {
    const size_t len = std::min(block, n - j0);
    Map term(term_.data(), len);
    const Map aj(a + j0, len);
    term = (T(1) - aj.square() + T(1e-6)).log();
    for (size_t s0 = 0; s0 < len; s0 += A) {
      const size_t rk = (j0 + s0) / A, i = rk / repeats * A;
      T lp = 0;
      for (int d = 0; d < A; ++d) {
        const T e = eps[j0 + s0 + d];
        lp += -T(0.5) * e * e - ls_[i + d] - halfLog2Pi - term_[s0 + d];
      }
      logProb[rk] = lp;
    }
  }
}

template <class T>
void GaussianPolicy<T>::sample(const T* obs, const T* eps, int rows, T* action, T* logProb) {
  trunk(obs, rows);
  logStd_.forward(h2_.data(), rows, logStd_raw_.data());
  const size_t nA = static_cast<size_t>(rows) * actDim_;
  std::copy(eps, eps + nA, eps_.data());
  squash(eps, rows, 1, z_.data(), a_.data(), logProb);
  std::copy(a_.data(), a_.data() + nA, action);
}

template <class T>
void GaussianPolicy<T>::sampleRepeated(const T* obs, const T* eps, int rows, int repeats, T* action,
                                       T* logProb) {
  if (repeats < 1) throw std::invalid_argument("GaussianPolicy::sampleRepeated: repeats < 1");
  trunk(obs, rows);
  logStd_.forward(h2_.data(), rows, logStd_raw_.data());
  rows_ = 0;  // nothing kept for backward()
  squash(eps, rows, repeats, action, action, logProb);
}

template <class T>
void GaussianPolicy<T>::deterministic(const T* obs, int rows, T* action) {
  trunk(obs, rows);
  const size_t n = static_cast<size_t>(rows) * actDim_;
  for (size_t i = 0; i < n; ++i) action[i] = std::tanh(mu_[i]);
}

template <class T>
void GaussianPolicy<T>::backward(const T* dAction, const T* dLogProb, int rows) {
  if (rows_ == 0)
    throw std::logic_error(
        "GaussianPolicy::backward: no sample() to go back through (none yet, or a "
        "sampleRepeated() since, which keeps nothing)");
  if (rows != rows_) throw std::logic_error("GaussianPolicy::backward: rows differ from sample()");
  const int A = actDim_;
  for (int r = 0; r < rows; ++r) {
    const T dlp = dLogProb ? dLogProb[r] : T(0);
    for (int d = 0; d < A; ++d) {
      const size_t i = static_cast<size_t>(r) * A + d;
      const T a = a_[i];
      const T sech2 = T(1) - a * a;
      // d/dz of -log(1 - tanh(z)^2 + 1e-6) is 2 tanh(z) sech^2(z) / (sech^2(z) + 1e-6).
      const T dz = dAction[i] * sech2 + dlp * T(2) * a * sech2 / (sech2 + T(1e-6));
      dMu_[i] = dz;
      // z = mu + exp(ls) eps and log pi has -ls: d/dls = dz * sigma * eps - dlp, zero when clamped.
      const T raw = logStd_raw_[i];
      const bool inside = raw > T(kLogStdMin) && raw < T(kLogStdMax);
      dLogStd_[i] = inside ? dz * sigma_[i] * eps_[i] - dlp : T(0);
    }
  }
  const size_t nh = static_cast<size_t>(rows) * hidden_;
  mean_.backward(h2_.data(), dMu_.data(), rows, dH2_.data(), true);
  logStd_.backward(h2_.data(), dLogStd_.data(), rows, dH1_.data(), true);
  for (size_t i = 0; i < nh; ++i) dH2_[i] += dH1_[i];
  nn::activationBackward(nn::Activation::kReLU, h2_.data(), dH2_.data(), nh, dH2_.data());
  l2_.backward(h1_.data(), dH2_.data(), rows, dH1_.data(), true);
  nn::activationBackward(nn::Activation::kReLU, h1_.data(), dH1_.data(), nh, dH1_.data());
  l1_.backward(obs_.data(), dH1_.data(), rows, nullptr, true);
}

template class GaussianPolicy<float>;
template class GaussianPolicy<double>;

}  // namespace rl
}  // namespace e2dc
