#include "sim_diagnostics.h"

#include "health_status.h"

namespace e2dc {
namespace nodes {

SimDiagnostics::SimDiagnostics(ros::NodeHandle nh, ros::NodeHandle pnh, bool lockstep,
                               double period)
    : lockstep_(lockstep), updater_(nh, pnh) {
  tracker_.start(ros::WallTime::now().toSec());
  updater_.setHardwareID("none");
  updater_.add("simulation", this, &SimDiagnostics::report);
  timer_ = nh.createWallTimer(ros::WallDuration(period),
                              [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void SimDiagnostics::afterStep(const sim::StepResult& r) {
  tracker_.onStep(r.diverged, r.warning, r.terminated || r.truncated, ros::WallTime::now().toSec());
}

void SimDiagnostics::report(diagnostic_updater::DiagnosticStatusWrapper& status) {
  fillStatus(train::simHealth(tracker_.report(lockstep_, ros::WallTime::now().toSec())), status);
}

}  // namespace nodes
}  // namespace e2dc
