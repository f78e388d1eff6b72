// Candidate selection: each of L candidate actions has N return quantiles (ascending); the chosen
// one is the argmax of its score under the selection rule (the first on ties):
//   ucb:    mean + lambda * std   (population std over the N values; the paper's rule)
//   mean:   mean
//   cvar:   the mean of the lowest ceil(riskLevel * N) quantiles (a risk-averse choice)
//   sample: mean (one policy sample has nothing to choose between; its summary shows the mean)
// Mean and std are filled for every rule.
#pragma once

#include "e2dc/rl/config.h"

namespace e2dc {
namespace rl {

// quantiles (L x N) -> mean, std, score (L each). Returns the chosen index.
template <class T>
int selectCandidate(Selection rule, const T* quantiles, int L, int N, double lambda,
                    double riskLevel, T* mean, T* stdDev, T* score);

// The paper's rule: selectCandidate with Selection::kUcb.
template <class T>
int selectUcb(const T* quantiles, int L, int N, double lambda, T* mean, T* stdDev, T* score);

// How many of N quantiles the cvar rule averages: ceil(riskLevel * N), at least 1.
int cvarCount(double riskLevel, int N);

}  // namespace rl
}  // namespace e2dc
