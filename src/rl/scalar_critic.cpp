#include "e2dc/rl/scalar_critic.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "e2dc/nn/activations.h"

namespace e2dc {
namespace rl {

template <class T>
ScalarCritic<T>::ScalarCritic(int obsDim, int actDim, int hidden, int maxBase)
    : inputDim_(obsDim + actDim),
      hidden_(hidden),
      maxBase_(maxBase),
      l1_(&params_, "l1", obsDim + actDim, hidden),
      l2_(&params_, "l2", hidden, hidden),
      l3_(&params_, "out", hidden, 1),
      l1Split_(&params_, &l1_, obsDim, maxBase) {
  params_.finalize();
  sa_.resize(static_cast<size_t>(maxBase) * inputDim_);
  h1_.resize(static_cast<size_t>(maxBase) * hidden);
  h2_.resize(static_cast<size_t>(maxBase) * hidden);
  d1_.resize(static_cast<size_t>(maxBase) * hidden);
  d2_.resize(static_cast<size_t>(maxBase) * hidden);
}

template <class T>
void ScalarCritic<T>::init(Rng& rng) {
  // rlkit's FlattenMlp: fanin_init hidden layers with biases 0.1, the last layer U(+-3e-3).
  l1_.initRlkitHidden(rng);
  l2_.initRlkitHidden(rng);
  l3_.initUniform(rng, 3e-3, 3e-3);
}

template <class T>
void ScalarCritic<T>::forward(const T* sa, const T* /*tauHat*/, int nBase, int nFrac, T* out) {
  if (nFrac != 1) throw std::invalid_argument("ScalarCritic::forward: nFrac must be 1");
  if (nBase > maxBase_ || nBase < 1)
    throw std::out_of_range("ScalarCritic::forward: rows exceed the workspace");
  n_ = nBase;
  kept_ = true;
  std::copy(sa, sa + static_cast<size_t>(nBase) * inputDim_, sa_.data());
  l1_.forward(sa_.data(), nBase, h1_.data());
  hiddenLayers(nBase, out);
}

// From l1's output in h1_ on.
template <class T>
void ScalarCritic<T>::hiddenLayers(int nBase, T* out) {
  const size_t nh = static_cast<size_t>(nBase) * hidden_;
  nn::activationForward(nn::Activation::kReLU, h1_.data(), nh, h1_.data());
  l2_.forward(h1_.data(), nBase, h2_.data());
  nn::activationForward(nn::Activation::kReLU, h2_.data(), nh, h2_.data());
  l3_.forward(h2_.data(), nBase, out);
}

template <class T>
void ScalarCritic<T>::prepareRepeated(int nObs, int repeats) {
  l1Split_.prepare(nObs, repeats);
}

template <class T>
void ScalarCritic<T>::evaluateRepeated(const T* obs, const T* act, int nObs, int repeats,
                                       const T* /*tauHat*/, int nFrac, T* out) {
  if (nFrac != 1) throw std::invalid_argument("ScalarCritic::evaluateRepeated: nFrac must be 1");
  const int nBase = nObs * repeats;
  if (nBase > maxBase_ || nObs < 1 || repeats < 1)
    throw std::out_of_range("ScalarCritic::evaluateRepeated: rows exceed the workspace");
  n_ = nBase;
  kept_ = false;
  l1Split_.forward(obs, act, nObs, repeats, h1_.data());
  hiddenLayers(nBase, out);
}

template <class T>
void ScalarCritic<T>::backward(const T* dOut, bool paramGrad, T* dSa) {
  if (!paramGrad && !dSa) return;
  if (!kept_)
    throw std::logic_error(
        "ScalarCritic::backward: no forward() to go back through (none yet, or an "
        "evaluateRepeated() since, which keeps no input)");
  const size_t nh = static_cast<size_t>(n_) * hidden_;
  l3_.backward(h2_.data(), dOut, n_, d2_.data(), paramGrad);
  nn::activationBackward(nn::Activation::kReLU, h2_.data(), d2_.data(), nh, d2_.data());
  l2_.backward(h1_.data(), d2_.data(), n_, d1_.data(), paramGrad);
  nn::activationBackward(nn::Activation::kReLU, h1_.data(), d1_.data(), nh, d1_.data());
  l1_.backward(sa_.data(), d1_.data(), n_, dSa, paramGrad);
}

template class ScalarCritic<float>;
template class ScalarCritic<double>;

}  // namespace rl
}  // namespace e2dc
