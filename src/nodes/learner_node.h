// The learner node: train::LearnerService (the LearnerLoop with the intake, weight pushes,
// checkpoint lifecycle and pruning of a learner fed over the network; learner_service.h) on the
// ROS graph; this file only converts messages and parameters, logs and calls the agents' services.
//   ~transitions (in):  e2dc/Transition from every agent; bad ones are refused with a warning.
//   ~progress (out):    e2dc/Progress, the allowance the agents throttle themselves by.
//   ~stats (out):       e2dc/LearnerStats, every stats_period seconds and after each checkpoint.
// One training thread: callbacks run between updates, so the replay buffer needs no lock; weight
// pushes run on WeightPusher's threads, one per agent, so no agent can stall training, and
// checkpoints on LearnerLoop's writer thread (from a frozen replay buffer, see learner_loop.h).
#pragma once

#include <ros/ros.h>

#include <ros/callback_queue.h>
#include <ros/spinner.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/GetWeights.h"
#include "e2dc/SetWeights.h"
#include "e2dc/Transition.h"
#include "e2dc/train/learner_service.h"
#include "e2dc/util/byte_bounded_queue.h"
#include "learner_diagnostics.h"
#include "params.h"
#include "weight_pusher.h"

namespace e2dc {
namespace nodes {

class LearnerNode {
 public:
  // Throws std::runtime_error naming the bad parameter or the checkpoint that failed to load.
  LearnerNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  // Trains until ROS shuts down, then writes the final checkpoint; false if that failed (logged).
  bool run();

 private:
  // Runs on the intake thread: sizes the message, drops one larger than this task's transitions
  // or beyond transition_queue_bytes, and queues the rest for the training thread.
  void onTransitionIntake(const Transition::ConstPtr& msg);
  void onTransition(const Transition::ConstPtr& msg);
  bool onGetWeights(GetWeights::Request& req, GetWeights::Response& res);
  void publishProgress();
  // learner_node_io.cpp: what leaves the node.
  void publishStats();
  void logProgress();
  // The current weights to the agents LearnerLoop::pushTargets names.
  void pushWeights();
  std::shared_ptr<const SetWeights::Request> weightsRequest();
  // Forgets silent agents, reports late pushes and republishes the progress, 4 times a second.
  void housekeeping(const ros::WallTime& now);
  // Starts a background checkpoint when one is due and reports one that has finished.
  void pollCheckpoint(const ros::WallTime& now);
  // At shutdown: the checkpoint in progress finished, then the final one written (blocking).
  bool finalCheckpoint();

  ros::NodeHandle nh_, pnh_;
  train::Settings settings_;
  std::unique_ptr<train::LearnerService> service_;
  train::LearnerLoop* loop_ = nullptr;  // service_'s
  std::unique_ptr<WeightPusher> pusher_;

  ros::Subscriber transitionSub_;
  // Transitions arrive on their own queue and thread, so roscpp's queue (counted in messages)
  // never fills while an update runs; ours is counted in bytes.
  ros::CallbackQueue intakeQueue_;
  std::unique_ptr<ros::AsyncSpinner> intakeSpinner_;
  std::unique_ptr<ByteBoundedQueue<Transition::ConstPtr>> inbox_;
  ros::ServiceServer getWeightsSrv_;
  ros::Publisher progressPub_, statsPub_;
  bool progressDirty_ = true;

  uint64_t pushedVersion_ = 0;
  ros::WallTime lastStats_, lastLog_, lastHousekeeping_;
  int64_t logUpdates_ = 0, statsUpdates_ = 0, statsTransitions_ = 0;
  RefusalLog refusals_;
  std::unique_ptr<LearnerDiagnostics> diagnostics_;  // /diagnostics (learner_diagnostics.cpp)
};

}  // namespace nodes
}  // namespace e2dc
