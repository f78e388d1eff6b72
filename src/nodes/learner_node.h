// The learner node: transitions from any number of agents into one replay buffer, the configured
// variant's updates at the configured update-to-data ratio, weights pushed to every agent's
// `set_weights` every push_every updates, statistics, and checkpoints (every checkpoint_every
// updates and at shutdown) that a relaunch resumes from.
//   ~transitions (in):  e2dc/Transition from every agent; bad ones are refused with a warning.
//   ~progress (out):    e2dc/Progress, the allowance the agents throttle themselves by.
//   ~stats (out):       e2dc/LearnerStats, every stats_period seconds and after each checkpoint.
// One thread: callbacks run between updates, so the replay buffer needs no lock.
#pragma once

#include <ros/ros.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/LearnerStats.h"
#include "e2dc/Progress.h"
#include "e2dc/Transition.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "params.h"

namespace e2dc {
namespace nodes {

class LearnerNode {
 public:
  // Throws std::runtime_error naming the bad parameter or the checkpoint that failed to load.
  LearnerNode(ros::NodeHandle nh, ros::NodeHandle pnh);
  // Trains until ROS shuts down, then writes the final checkpoint.
  void run();

 private:
  struct Agent {
    uint64_t lastSeq = 0;
    double episodeReturn = 0;  // of the agent's current episode, from its transitions
    ros::ServiceClient client;
  };

  void onTransition(const Transition::ConstPtr& msg);
  bool mayUpdate() const;
  void update();
  uint64_t allowedTransitions() const;
  void publishProgress();
  // learner_node_io.cpp: what leaves the node.
  void publishStats();
  void logProgress();
  void pushWeights();
  bool saveCheckpoint();
  void resume();
  Agent& agent(const std::string& id);

  ros::NodeHandle nh_, pnh_;
  rl::LearnerConfig lc_;
  rl::ActorConfig ac_;
  std::unique_ptr<rl::Learner<float>> learner_;
  std::unique_ptr<rl::ReplayBuffer> replay_;
  rl::Batch<float> batch_;
  rl::UpdateStats last_;

  int64_t learningStarts_ = 0, pushEvery_ = 0, checkpointEvery_ = 0, slack_ = 0;
  double ratio_ = 1.0, statsPeriod_ = 1.0, logPeriod_ = 5.0;
  std::string checkpoint_;
  std::map<std::string, Agent> agents_;

  ros::Subscriber transitionSub_;
  ros::Publisher progressPub_, statsPub_;
  bool progressDirty_ = true;

  uint64_t refused_ = 0, pushes_ = 0, pushFailures_ = 0, pushedVersion_ = 0;
  uint64_t checkpointUpdates_ = 0, resumedUpdates_ = 0, resumedReplay_ = 0;
  bool resumed_ = false;
  ros::WallTime lastStats_, lastLog_;
  int64_t logUpdates_ = 0;
  uint64_t episodes_ = 0;
  std::vector<double> recentReturns_;  // the last kRecent episode returns, as a ring
  static constexpr size_t kRecent = 20;
  double recentReturn() const;
  int64_t statsUpdates_ = 0, statsTransitions_ = 0;
  RefusalLog refusals_, pushRefusals_;
};

}  // namespace nodes
}  // namespace e2dc
