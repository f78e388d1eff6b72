// UCB candidate selection: each of L candidates has N return quantiles; its score is
// mean + lambda * std (population std over the N values); the chosen candidate is the argmax
// (the first one on ties).
#pragma once

namespace e2dc {
namespace rl {

// quantiles (L x N) -> mean, std, score (L each). Returns the chosen index.
template <class T>
int selectUcb(const T* quantiles, int L, int N, double lambda, T* mean, T* stdDev, T* score);

}  // namespace rl
}  // namespace e2dc
