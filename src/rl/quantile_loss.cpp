#include "e2dc/rl/quantile_loss.h"

#include <cstddef>

namespace e2dc {
namespace rl {

namespace {

// One atom's term of Z_i's loss and gradient, added to *l and *g.
template <class T>
inline void addAtomTerm(T y, T w, T z, T tau, T kappa, double* l, double* g) {
  const T u = y - z;
  const T below = u < T(0) ? T(1) : T(0);  // 1{y_j < Z_i}
  const T k = tau - below;
  const T absK = k < T(0) ? -k : k;
  *l += static_cast<double>(w * absK * huber(u, kappa));
  *g -= static_cast<double>(w * absK * huberGrad(u, kappa));  // d/dZ = -d/du
}

// Independent partial sums over the atoms, combined in a fixed order: the compiler vectorises
// the lanes (one ordered sum would keep the loop scalar), and the bits stay the same every run.
constexpr int kLanes = 8;

}  // namespace

template <class T>
double quantileHuberLoss(const T* pred, const T* tauHat, int rows, int n, const T* atoms,
                         const T* weights, int a, T kappa, T* dPred) {
  const double scale = 1.0 / (static_cast<double>(rows) * n);
  double total = 0;
#pragma omp parallel for schedule(static) reduction(+ : total) if (rows >= 64)
  for (int r = 0; r < rows; ++r) {
    const T* z = pred + static_cast<size_t>(r) * n;
    const T* tau = tauHat + static_cast<size_t>(r) * n;
    const T* y = atoms + static_cast<size_t>(r) * a;
    const T* w = weights + static_cast<size_t>(r) * a;
    double rowLoss = 0;
    for (int i = 0; i < n; ++i) {
      double lLane[kLanes] = {}, gLane[kLanes] = {};
      int j = 0;
      for (; j + kLanes <= a; j += kLanes)
        for (int l = 0; l < kLanes; ++l)
          addAtomTerm(y[j + l], w[j + l], z[i], tau[i], kappa, &lLane[l], &gLane[l]);
      double li = 0, gi = 0;
      for (; j < a; ++j) addAtomTerm(y[j], w[j], z[i], tau[i], kappa, &li, &gi);
      for (int l = 0; l < kLanes; ++l) li += lLane[l], gi += gLane[l];
      rowLoss += li;
      if (dPred) dPred[static_cast<size_t>(r) * n + i] = static_cast<T>(gi * scale);
    }
    total += rowLoss;
  }
  return total * scale;
}

template <class T>
double weightedSquaredLoss(const T* pred, int rows, const T* atoms, const T* weights, int a,
                           T* dPred) {
  const double scale = 1.0 / rows;
  double total = 0;
  for (int r = 0; r < rows; ++r) {
    const T* y = atoms + static_cast<size_t>(r) * a;
    const T* w = weights + static_cast<size_t>(r) * a;
    double l = 0, g = 0;
    for (int j = 0; j < a; ++j) {
      const double d = static_cast<double>(pred[r]) - y[j];
      l += w[j] * d * d;
      g += 2.0 * w[j] * d;
    }
    total += l;
    if (dPred) dPred[r] = static_cast<T>(g * scale);
  }
  return total * scale;
}

template double quantileHuberLoss<float>(const float*, const float*, int, int, const float*,
                                         const float*, int, float, float*);
template double quantileHuberLoss<double>(const double*, const double*, int, int, const double*,
                                          const double*, int, double, double*);
template double weightedSquaredLoss<float>(const float*, int, const float*, const float*, int,
                                           float*);
template double weightedSquaredLoss<double>(const double*, int, const double*, const double*, int,
                                            double*);

}  // namespace rl
}  // namespace e2dc
