#include "e2dc/rl/fractions.h"

namespace e2dc {
namespace rl {

template <class T>
void sampleFractions(Fractions type, int rows, int n, Rng& rng, T* tauHat, T* weight) {
  for (int r = 0; r < rows; ++r) {
    T* th = tauHat + static_cast<size_t>(r) * n;
    // Without weights, tauHat holds each cell's width until its fraction is written over it.
    T* w = weight ? weight + static_cast<size_t>(r) * n : th;
    if (type == Fractions::kFixed) {
      for (int i = 0; i < n; ++i) {
        w[i] = T(1) / T(n);
        th[i] = (T(i) + T(0.5)) / T(n);
      }
      continue;
    }
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double p = rng.uniform() + 0.1;
      w[i] = static_cast<T>(p);
      sum += p;
    }
    double prev = 0, cum = 0;
    for (int i = 0; i < n; ++i) {
      const double p = static_cast<double>(w[i]) / sum;
      cum += p;
      w[i] = static_cast<T>(p);
      th[i] = static_cast<T>(0.5 * (cum + prev));
      prev = cum;
    }
  }
}

template void sampleFractions<float>(Fractions, int, int, Rng&, float*, float*);
template void sampleFractions<double>(Fractions, int, int, Rng&, double*, double*);

}  // namespace rl
}  // namespace e2dc
