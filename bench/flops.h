// FLOPs of one learner update and one UCB decision, counted from the layer shapes (multiply-adds
// of the dense products count 2; elementwise work is left out, so these are the matrix-product
// FLOPs that bound the achievable time).
#pragma once

#include "e2dc/rl/actor.h"
#include "e2dc/rl/config.h"

namespace e2dc {
namespace bench {

// Forward FLOPs of one critic over nBase (s, a) rows with nFrac fractions each.
inline double criticForwardFlops(const rl::LearnerConfig& c, double nBase, double nFrac) {
  const double H = c.hidden, E = c.embedDim, D = c.obsDim + c.actDim, rows = nBase * nFrac;
  return 2 * nBase * D * H + 2 * rows * E * H + 2 * rows * H * H + 2 * rows * H;
}
// Backward: input gradients of base, merge and head; weight gradients of all (tau included).
inline double criticBackwardFlops(const rl::LearnerConfig& c, double nBase, double nFrac,
                                  bool paramGrad) {
  const double H = c.hidden, E = c.embedDim, D = c.obsDim + c.actDim, rows = nBase * nFrac;
  double f = 2 * rows * H * H + 2 * rows * H + 2 * nBase * D * H;  // dX of head, out, base
  if (paramGrad) f += 2 * rows * H * H + 2 * rows * H + 2 * rows * E * H + 2 * nBase * D * H;
  return f;
}
inline double policyForwardFlops(const rl::LearnerConfig& c, double rows) {
  const double H = c.hidden;
  return 2 * rows * (c.obsDim * H + H * H + 2 * H * c.actDim);
}

// The target critics' forward on B next states with K actions each: the states' part of the first
// layer runs once per state (Critic::evaluateRepeated).
inline double targetCriticFlops(const rl::LearnerConfig& c, double B, double K, double M) {
  const double H = c.hidden, O = c.obsDim;
  return criticForwardFlops(c, B * K, M) - 2 * B * K * O * H + 2 * B * O * H;
}

inline double updateFlops(const rl::LearnerConfig& c) {
  const double B = c.batchSize, N = c.numQuantiles, M = c.targetQuantiles, K = c.targetActions;
  double f = 0;
  f += 2 * policyForwardFlops(c, B);       // step 1 and again for step 6
  f += policyForwardFlops(c, B);           // target actions: one trunk pass per next state
  f += 2 * targetCriticFlops(c, B, K, M);  // target critics
  f += 2 * (criticForwardFlops(c, B, N) + criticBackwardFlops(c, B, N, true));   // critic steps
  f += 2 * (criticForwardFlops(c, B, N) + criticBackwardFlops(c, B, N, false));  // policy term
  f += 2 * policyForwardFlops(c, B);  // policy backward, about its forward twice
  return f;
}

// One exploring decision with the tau embedding of the fixed fractions cached.
inline double decisionFlops(const rl::LearnerConfig& c, const rl::ActorConfig& a) {
  const double L = rl::scoresCandidates(a.selection) ? a.candidates : 1, N = a.numQuantiles;
  const double H = c.hidden;
  const double D = c.obsDim + c.actDim;
  return policyForwardFlops(c, L) + 2 * (2 * L * D * H + 2 * L * N * H * H + 2 * L * N * H);
}

}  // namespace bench
}  // namespace e2dc
