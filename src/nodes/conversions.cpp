#include "conversions.h"

#include <cmath>
#include <sstream>

namespace e2dc {
namespace nodes {

void decisionToSummary(const rl::Decision& d, QuantileSummary* msg) {
  msg->candidates = static_cast<uint32_t>(d.candidates);
  msg->action_dim = static_cast<uint32_t>(d.actDim);
  msg->summary_quantiles = static_cast<uint32_t>(d.quantiles);
  msg->chosen = static_cast<uint32_t>(d.chosen);
  msg->rule = rl::ruleName(d.rule);
  msg->lambda = static_cast<float>(d.lambda);
  msg->risk_level = static_cast<float>(d.riskLevel);
  const size_t L = static_cast<size_t>(d.candidates);
  msg->actions.assign(d.actions.begin(), d.actions.begin() + L * d.actDim);
  msg->mean.assign(d.mean.begin(), d.mean.begin() + L);
  msg->std.assign(d.stdDev.begin(), d.stdDev.begin() + L);
  msg->score.assign(d.score.begin(), d.score.begin() + L);
  if (d.quantiles > 0) {
    msg->fractions = d.fractions;
    msg->values.assign(d.values.begin(),
                       d.values.begin() + static_cast<size_t>(d.candidates) * d.quantiles);
  } else {
    msg->fractions.clear();
    msg->values.clear();
  }
}

}  // namespace nodes
}  // namespace e2dc
