#include "agent_diagnostics.h"

#include "health_status.h"

namespace e2dc {
namespace nodes {

AgentDiagnostics::AgentDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh,
                                   const train::AgentLoop& loop,
                                   const train::HealthSettings& thresholds)
    : loop_(loop), thresholds_(thresholds), updater_(nh, pnh) {
  tracker_.start(loop.actor().version(), ros::WallTime::now().toSec());
  updater_.setHardwareID("none");
  updater_.add("acting", this, &AgentDiagnostics::report);
  timer_ = nh.createWallTimer(ros::WallDuration(thresholds_.period),
                              [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void AgentDiagnostics::afterTry(bool acted, const ros::WallTime& start) {
  const ros::WallTime now = ros::WallTime::now();
  tracker_.onTry(acted, (now - start).toSec(), loop_.pending(), now.toSec());
  tracker_.noteVersion(loop_.actor().version(), now.toSec());
}

void AgentDiagnostics::report(diagnostic_updater::DiagnosticStatusWrapper& status) {
  train::AgentState s;
  s.eval = loop_.eval();
  s.throttled = loop_.throttled();
  s.warmup = loop_.inWarmup();
  s.rule = rl::ruleName(loop_.nextRule());
  s.decisions = loop_.decisions();
  s.published = loop_.published();
  s.policyVersion = loop_.actor().version();
  fillStatus(train::agentHealth(tracker_.report(s, ros::WallTime::now().toSec()), thresholds_),
             status);
}

}  // namespace nodes
}  // namespace e2dc
