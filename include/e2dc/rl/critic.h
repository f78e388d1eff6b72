// What the learner and the actor need from a critic, quantile or scalar. Inputs are (state, action)
// rows sa (nBase x (obs + act)); a quantile critic evaluates each row at nFrac fractions, giving
// nBase*nFrac values in row-major (base, fraction) order. A scalar critic takes nFrac == 1.
// Each critic owns a workspace sized once at construction for maxBase rows and maxRows values.
#pragma once

#include "e2dc/nn/param_set.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace rl {

template <class T>
class Critic {
 public:
  virtual ~Critic() = default;

  virtual nn::ParamSet<T>& params() = 0;
  virtual const nn::ParamSet<T>& params() const = 0;
  virtual void init(Rng& rng) = 0;
  virtual bool isQuantile() const = 0;
  virtual int inputDim() const = 0;
  virtual int maxBase() const = 0;
  virtual int maxRows() const = 0;

  // out (nBase*nFrac) = Z(sa, tauHat); tauHat (nBase*nFrac) is ignored by a scalar critic.
  // Keeps the activations that backward() needs.
  virtual void forward(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) = 0;
  // Backward through the last forward(): dOut (nBase*nFrac) -> parameter gradients accumulated
  // into params().grad() when paramGrad, and dSa (nBase x inputDim) when dSa is not null.
  virtual void backward(const T* dOut, bool paramGrad, T* dSa) = 0;
  // forward() for values only (the target's passes): no backward() may follow.
  virtual void evaluate(const T* sa, const T* tauHat, int nBase, int nFrac, T* out) {
    forward(sa, tauHat, nBase, nFrac, out);
  }
  // evaluate() on nObs states with `repeats` actions each (the target's K next actions): base row
  // r*repeats + k is (obs_r, act_(r*repeats+k)), obs (nObs x obsDim), act ((nObs*repeats) x
  // actDim). The states' part of the first layer runs once per state, not once per row.
  virtual void evaluateRepeated(const T* obs, const T* act, int nObs, int repeats, const T* tauHat,
                                int nFrac, T* out) = 0;
  // Creates evaluateRepeated()'s products for nObs states x repeats (allocates).
  virtual void prepareRepeated(int nObs, int repeats) = 0;
  // Rows per tile of the per-fraction passes (0: each layer over all rows at once), rounded down
  // to whole base rows; a critic without per-fraction rows ignores it. Prepares the products of
  // the new tile shapes (allocates).
  virtual void setTileRows(int rows) { (void)rows; }

  // The actor's inference path: embed n fractions once (into n x embeddingWidth() values), then
  // forward every base row against them. A scalar critic has no embedding (width 0): it ignores
  // the fractions and gives one value per row (nFrac must be 1).
  virtual int embeddingWidth() const = 0;
  virtual void embedFractions(const T* tauHat, int n, T* emb) = 0;
  virtual void forwardWithEmbedding(const T* sa, const T* emb, int nBase, int nFrac, T* out) = 0;
};

}  // namespace rl
}  // namespace e2dc
