// Candidate selection: each of L candidates has N return quantiles (ascending); the chosen one is
// the argmax of its score (the first on ties):
//   ucb:  mean + lambda * std   (population std over the N values; the paper's rule)
//   mean: mean
//   cvar: the mean of the lowest ceil(riskLevel * N) quantiles (a risk-averse choice)
#pragma once

#include "e2dc/rl/config.h"

namespace e2dc {
namespace rl {

// quantiles (L x N) -> mean, std, score (L each). Returns the chosen index.
template <class T>
int selectUcb(const T* quantiles, int L, int N, double lambda, T* mean, T* stdDev, T* score);

template <class T>
int selectCandidate(Selection rule, const T* quantiles, int L, int N, double lambda,
                    double riskLevel, T* mean, T* stdDev, T* score);

// How many of N quantiles the cvar rule averages: ceil(riskLevel * N), at least 1.
int cvarCount(double riskLevel, int N);

}  // namespace rl
}  // namespace e2dc
