#include "e2dc/rl/candidate_selector.h"

#include <cmath>
#include <cstddef>

namespace e2dc {
namespace rl {

int cvarCount(double riskLevel, int N) {
  const int k = static_cast<int>(std::ceil(riskLevel * N - 1e-9));
  return k < 1 ? 1 : (k > N ? N : k);
}

template <class T>
int selectUcb(const T* quantiles, int L, int N, double lambda, T* mean, T* stdDev, T* score) {
  return selectCandidate(Selection::kUcb, quantiles, L, N, lambda, 0.0, mean, stdDev, score);
}

template <class T>
int selectCandidate(Selection rule, const T* quantiles, int L, int N, double lambda,
                    double riskLevel, T* mean, T* stdDev, T* score) {
  const int k = rule == Selection::kCvar ? cvarCount(riskLevel, N) : 0;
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
    if (rule == Selection::kUcb) {
      score[l] = static_cast<T>(m + lambda * s);
    } else if (rule == Selection::kCvar) {
      double tail = 0;
      for (int n = 0; n < k; ++n) tail += q[n];
      score[l] = static_cast<T>(tail / k);
    } else {  // mean, sample
      score[l] = static_cast<T>(m);
    }
    if (score[l] > score[best]) best = l;
  }
  return best;
}

template int selectCandidate<float>(Selection, const float*, int, int, double, double, float*,
                                    float*, float*);
template int selectCandidate<double>(Selection, const double*, int, int, double, double, double*,
                                     double*, double*);
template int selectUcb<float>(const float*, int, int, double, float*, float*, float*);
template int selectUcb<double>(const double*, int, int, double, double*, double*, double*);

}  // namespace rl
}  // namespace e2dc
