// The learner's /diagnostics: status "<node>: training" every diag_period s (default 1)
// through diagnostic_updater, from train::LearnerHealthTracker (train/health.h). The training
// loop only notes its state on every pass; the reports come from a thread of their own, so a
// training thread stuck in a checkpoint write or a weight push shows as stalled (WARN after
// diag_stall_warn s, ERROR after diag_stall_error s) instead of going silent.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <mutex>

#include "e2dc/train/health.h"
#include "e2dc/train/learner_loop.h"

namespace e2dc {
namespace nodes {

class LearnerDiagnostics {
 public:
  // Starts reporting at once (the loop's state now: a resumed one included).
  LearnerDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh, const train::LearnerLoop& loop);
  ~LearnerDiagnostics();
  // On every pass of the training loop, from the training thread: a lock and a few copies.
  void observe(const train::LearnerLoop& loop, const ros::WallTime& now);

 private:
  void report(diagnostic_updater::DiagnosticStatusWrapper& status);

  const train::HealthSettings thresholds_;
  const int64_t utdSlack_;
  const bool checkpointing_;
  std::mutex mutex_;  // guards tracker_ between the training thread and the reporting one
  train::LearnerHealthTracker tracker_;
  ros::CallbackQueue queue_;  // the reporting thread's own: the training loop drains the global one
  diagnostic_updater::Updater updater_;
  ros::WallTimer timer_;
  ros::AsyncSpinner spinner_;
};

}  // namespace nodes
}  // namespace e2dc
