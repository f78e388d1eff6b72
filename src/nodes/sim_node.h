// The simulator node: one core task (by name, or a user's MJCF for it) stepped on actions.
//   lockstep: one step per action answering the current observation (training);
//   realtime: a step every dt / realtime_factor with the latest action.
// Publishes `observation` (e2dc/Observation) after every step and at every episode start, the root
// body's pose as a tf2 transform (<namespace>/base) and, with scene_markers, every body's as
// <namespace>/<body> with a latched `scene_markers` (visualization_msgs/MarkerArray) of the task's
// shapes in those frames, republished when the layout changes (a walker's new terrain); with
// ray_markers, the task's rays on `scene_rays`. Serves `reset` (e2dc/Reset). Episodes reset
// themselves at a termination or the time limit. Actions of the wrong size or with NaN/Inf are
// refused with a warning naming the problem; the simulation is untouched. Reports on /diagnostics
// (sim_diagnostics.h).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/Marker.h>

#include <memory>
#include <string>
#include <vector>

#include "e2dc/Action.h"
#include "e2dc/Observation.h"
#include "e2dc/Reset.h"
#include "e2dc/sim/task.h"
#include "e2dc/util/rng.h"
#include "params.h"
#include "sim_diagnostics.h"

namespace e2dc {
namespace nodes {

class SimNode {
 public:
  // Throws std::runtime_error naming the bad parameter or task.
  SimNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onAction(const Action::ConstPtr& msg);
  bool onReset(Reset::Request& req, Reset::Response& res);
  void onStepTimer(const ros::WallTimerEvent&);
  void onResendTimer(const ros::WallTimerEvent&);

  // One environment step with action_ (publishes; resets at the episode's end).
  void step();
  void startEpisode();
  void publish(const sim::StepResult* result);
  void publishPose(bool force);
  // Reads the task's layout and publishes its markers, the first time and whenever the task's
  // scene version changes.
  void publishScene();

  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<sim::Task> task_;
  Rng rng_;
  bool lockstep_ = true;
  std::string worldFrame_, baseFrame_;
  double tfPeriod_ = 0.02;
  ros::WallTime lastTf_;

  ros::Publisher obsPub_;
  ros::Subscriber actionSub_;
  ros::ServiceServer resetSrv_;
  ros::WallTimer stepTimer_, resendTimer_;
  tf2_ros::TransformBroadcaster tf_;

  bool sceneMarkers_ = false, rayMarkers_ = false;
  std::string framePrefix_;  // <namespace>/ (empty in the root namespace)
  sim::SceneLayout layout_;
  bool sceneShown_ = false;
  uint64_t layoutVersion_ = 0;
  std::vector<sim::Pose> poses_;
  std::vector<sim::SceneRay> rays_;
  std::vector<geometry_msgs::TransformStamped> transforms_;  // base, then one per body
  visualization_msgs::Marker rayMarker_;
  ros::Publisher markersPub_, raysPub_;

  uint64_t episode_ = 0;
  bool started_ = false;
  std::vector<double> obs_, action_;
  std::vector<float> appliedAction_;
  Observation last_;  // the latest observation, resent while a lockstep step waits
  ros::WallTime lastPublish_;
  double resendPeriod_ = 1.0;
  RefusalLog refusals_;
  std::unique_ptr<SimDiagnostics> diagnostics_;  // /diagnostics
};

}  // namespace nodes
}  // namespace e2dc
