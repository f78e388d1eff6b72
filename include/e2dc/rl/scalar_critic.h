// The scalar Q critic of the `sac` variant: MLP (obs+act) -> H -> H -> 1 with ReLU.
#pragma once

#include <vector>

#include "e2dc/nn/linear.h"
#include "e2dc/nn/split_input_linear.h"
#include "e2dc/rl/critic.h"
#include "e2dc/util/aligned_vector.h"

namespace e2dc {
namespace rl {

template <class T>
class ScalarCritic : public Critic<T> {
 public:
  ScalarCritic(int obsDim, int actDim, int hidden, int maxBase);

  nn::ParamSet<T>& params() override { return params_; }
  const nn::ParamSet<T>& params() const override { return params_; }
  void init(Rng& rng) override;
  bool isQuantile() const override { return false; }
  int inputDim() const override { return inputDim_; }
  int maxBase() const override { return maxBase_; }
  int maxRows() const override { return maxBase_; }

  void forward(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) override;
  void backward(const T* dOut, bool paramGrad, T* dSa) override;
  void evaluateRepeated(const T* obs, const T* act, int nObs, int repeats, const T* tauHat,
                        int nFrac, T* out) override;
  void prepareRepeated(int nObs, int repeats) override;

  int embeddingWidth() const override { return 0; }
  void embedFractions(const T*, int, T*) override {}
  void forwardWithEmbedding(const T* sa, const T*, int nBase, int, T* out) override {
    forward(sa, nullptr, nBase, 1, out);
  }

 private:
  int inputDim_, hidden_, maxBase_;
  nn::ParamSet<T> params_;
  nn::Linear<T> l1_, l2_, l3_;
  nn::SplitInputLinear<T> l1Split_;  // l1_ on (state, repeated actions) rows
  AlignedVector<T> sa_, h1_, h2_, d1_, d2_;
  int n_ = 0;
  bool kept_ = false;  // the last pass kept its input for backward()

  void hiddenLayers(int nBase, T* out);
};

}  // namespace rl
}  // namespace e2dc
