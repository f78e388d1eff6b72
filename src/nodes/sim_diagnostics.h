// The simulator's /diagnostics: status "<node>: simulation" every diag_period s (default 1) through
// diagnostic_updater, from train::SimHealthTracker (train/health.h): step rate, episodes and
// divergences (WARN on one in the last period). On the node's spinner thread.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include "e2dc/sim/task.h"
#include "e2dc/train/health.h"

namespace e2dc {
namespace nodes {

class SimDiagnostics {
 public:
  // Reports every `period` s (diag_period).
  SimDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh, bool lockstep, double period);
  void afterStep(const sim::StepResult& r);

 private:
  void report(diagnostic_updater::DiagnosticStatusWrapper& status);

  const bool lockstep_;
  train::SimHealthTracker tracker_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer timer_;
};

}  // namespace nodes
}  // namespace e2dc
