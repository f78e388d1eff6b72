// The critic's quantile fractions. For each row, n fractions as midpoints tau_hat of a partition
// of [0, 1] with cell widths p (the weights of each fraction):
//   sampled: p_i = (u_i + 0.1) / sum_j (u_j + 0.1), u ~ U(0, 1), fresh per row (IQN's);
//   fixed:   p_i = 1/n, tau_hat_i = (i + 0.5)/n.
// tau_hat_0 = tau_0 / 2, tau_hat_i = (tau_i + tau_{i-1}) / 2 with tau = cumsum(p).
#pragma once

#include "e2dc/rl/config.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace rl {

// tauHat and weight are (rows x n); weight may be null (the same fractions, without their weights).
template <class T>
void sampleFractions(Fractions type, int rows, int n, Rng& rng, T* tauHat, T* weight);

}  // namespace rl
}  // namespace e2dc
