#include "e2dc/rl/ucb_selector.h"

#include <cmath>
#include <cstddef>

namespace e2dc {
namespace rl {

template <class T>
int selectUcb(const T* quantiles, int L, int N, double lambda, T* mean, T* stdDev, T* score) {
  int best = 0;
  for (int l = 0; l < L; ++l) {
    const T* q = quantiles + static_cast<size_t>(l) * N;
    double m = 0;
    for (int n = 0; n < N; ++n) m += q[n];
    m /= N;
    double v = 0;
    for (int n = 0; n < N; ++n) v += (q[n] - m) * (q[n] - m);
    const double s = std::sqrt(v / N);
    mean[l] = static_cast<T>(m);
    stdDev[l] = static_cast<T>(s);
    score[l] = static_cast<T>(m + lambda * s);
    if (score[l] > score[best]) best = l;
  }
  return best;
}

template int selectUcb<float>(const float*, int, int, double, float*, float*, float*);
template int selectUcb<double>(const double*, int, int, double, double*, double*, double*);

}  // namespace rl
}  // namespace e2dc
