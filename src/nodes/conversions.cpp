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

void transitionToMessage(const train::TransitionRecord& r, const std::string& agent,
                         const ros::Time& stamp, Transition* m) {
  m->header.stamp = stamp;
  m->agent = agent;
  m->seq = r.seq;
  m->episode = r.episode;
  m->step = r.step;
  m->observation = r.obs;
  m->action = r.action;
  m->reward = r.reward;
  m->next_observation = r.nextObs;
  m->terminal = r.terminal;
  m->truncated = r.truncated;
  m->policy_version = r.policyVersion;
  m->mac.clear();
}

train::TransitionView messageToTransition(const Transition& m, double now) {
  train::TransitionView t;
  t.agent = &m.agent;
  t.seq = m.seq;
  t.episode = m.episode;
  t.step = m.step;
  t.setArrays(m.observation, m.action, m.next_observation);
  t.reward = m.reward;
  t.terminal = m.terminal;
  t.truncated = m.truncated;
  t.policyVersion = m.policy_version;
  t.stampNs = m.header.stamp.toNSec();
  t.now = now;
  t.mac = m.mac.data();
  t.macSize = m.mac.size();
  return t;
}

train::TransitionSizes sizesOf(const Transition& m) {
  train::TransitionSizes s;
  s.obs = m.observation.size();
  s.action = m.action.size();
  s.nextObs = m.next_observation.size();
  s.agent = m.agent.size();
  s.mac = m.mac.size();
  return s;
}

}  // namespace nodes
}  // namespace e2dc
