// Critic losses against a target distribution given as weighted atoms.
#pragma once

namespace e2dc {
namespace rl {

// Smooth-L1 ("Huber", threshold kappa): 0.5 u^2 / kappa if |u| < kappa, else |u| - 0.5 kappa.
template <class T>
inline T huber(T u, T kappa) {
  const T a = u < T(0) ? -u : u;
  return a < kappa ? T(0.5) * u * u / kappa : a - T(0.5) * kappa;
}
template <class T>
inline T huberGrad(T u, T kappa) {
  return u > kappa ? T(1) : (u < -kappa ? T(-1) : u / kappa);
}

// Quantile Huber loss of predictions pred (rows x n) at fractions tauHat (rows x n) against atoms
// (rows x a) with weights (rows x a):
//   L = mean over rows and n of sum_j w_j |tau_n - 1{y_j < Z_n}| huber(y_j - Z_n).
// Writes dL/dpred (rows x n) into dPred when not null. Returns L.
template <class T>
double quantileHuberLoss(const T* pred, const T* tauHat, int rows, int n, const T* atoms,
                         const T* weights, int a, T kappa, T* dPred);

// Weighted squared error for a scalar critic: L = mean over rows of sum_j w_j (Q - y_j)^2.
template <class T>
double weightedSquaredLoss(const T* pred, int rows, const T* atoms, const T* weights, int a,
                           T* dPred);

}  // namespace rl
}  // namespace e2dc
