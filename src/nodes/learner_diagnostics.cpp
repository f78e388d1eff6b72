#include "learner_diagnostics.h"

#include "health_status.h"

namespace e2dc {
namespace nodes {

LearnerDiagnostics::LearnerDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh,
                                       const train::LearnerLoop& loop)
    : thresholds_(loop.settings().health),
      utdSlack_(loop.settings().loop.utdSlack),
      checkpointing_(!loop.settings().loop.checkpoint.empty()),
      updater_(nh, pnh),
      spinner_(1, &queue_) {
  observe(loop, ros::WallTime::now());
  updater_.setHardwareID("none");
  updater_.add("training", this, &LearnerDiagnostics::report);
  ros::NodeHandle own(nh);
  own.setCallbackQueue(&queue_);
  timer_ = own.createWallTimer(ros::WallDuration(thresholds_.period),
                               [this](const ros::WallTimerEvent&) { updater_.force_update(); });
  spinner_.start();
}

LearnerDiagnostics::~LearnerDiagnostics() {
  spinner_.stop();  // no report may run while the members go
}

void LearnerDiagnostics::observe(const train::LearnerLoop& loop, const ros::WallTime& now) {
  const train::LoopStats s = loop.stats();
  const bool due = loop.updateDue();
  const int agents = static_cast<int>(loop.agents().size());
  std::lock_guard<std::mutex> lock(mutex_);
  tracker_.observe(s, due, loop.lastPushUpdates(), agents, utdSlack_, checkpointing_, now.toSec());
}

void LearnerDiagnostics::report(diagnostic_updater::DiagnosticStatusWrapper& status) {
  train::LearnerHealthInput in;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    in = tracker_.report(ros::WallTime::now().toSec());
  }
  fillStatus(train::learnerHealth(in, thresholds_), status);
}

}  // namespace nodes
}  // namespace e2dc
