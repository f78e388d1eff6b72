// The agent's /diagnostics: status "<node>: acting" every diag_period s (default 1)
// through diagnostic_updater, from train::AgentHealthTracker (train/health.h): decision rate and
// wall time, policy version and age, the throttle (held or acting, and for how long) and the
// time since the last observation. On the
// node's one spinner thread, like everything else in the agent.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include "e2dc/train/agent_loop.h"
#include "e2dc/train/health.h"

namespace e2dc {
namespace nodes {

class AgentDiagnostics {
 public:
  AgentDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh, const train::AgentLoop& loop,
                   const train::HealthSettings& thresholds);
  // After every AgentLoop::act() that started at `start`: `acted` when it decided.
  void afterTry(bool acted, const ros::WallTime& start);
  // On every observation message.
  void onObservation() { tracker_.onObservation(ros::WallTime::now().toSec()); }

 private:
  void report(diagnostic_updater::DiagnosticStatusWrapper& status);

  const train::AgentLoop& loop_;
  const train::HealthSettings thresholds_;
  train::AgentHealthTracker tracker_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer timer_;
};

}  // namespace nodes
}  // namespace e2dc
