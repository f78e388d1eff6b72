// The agent node: the E2DC actor on a simulator's observations.
//   on `observation`: act (UCB over L policy candidates, one sample, or the deterministic policy in
//   eval mode; uniform-random for the first warmup_steps transitions), publish `action` and
//   `quantiles`, and publish the transition from the previous observation to the learner.
//   `set_weights`: new weights, checked whole by the actor and swapped in between two decisions.
//   <learner_ns>/progress: with `throttle`, the agent holds its next action while the learner is
//   behind its update-to-data ratio (see Progress.msg), so the ratio holds.
// Everything runs on one spinner thread, so a weights swap can never interleave with a decision.
#pragma once

#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

#include "e2dc/Action.h"
#include "e2dc/Observation.h"
#include "e2dc/Progress.h"
#include "e2dc/QuantileSummary.h"
#include "e2dc/SetWeights.h"
#include "e2dc/Transition.h"
#include "e2dc/rl/actor.h"
#include "e2dc/util/rng.h"
#include "params.h"

namespace e2dc {
namespace nodes {

class AgentNode {
 public:
  // Throws std::runtime_error naming the bad parameter, or the weights file that failed to load.
  AgentNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onObservation(const Observation::ConstPtr& msg);
  void onProgress(const Progress::ConstPtr& msg);
  bool onSetWeights(SetWeights::Request& req, SetWeights::Response& res);

  void loadInitialWeights(const std::string& checkpoint, const std::string& weightsFile);
  // Whether the learner lets this agent take one more step.
  bool mayProceed() const;
  // Acts on the pending observation if there is one and the learner allows it.
  void tryAct();
  void publishTransition(const Observation& next);

  ros::NodeHandle nh_, pnh_;
  rl::LearnerConfig lc_;
  rl::ActorConfig ac_;
  std::unique_ptr<rl::Actor> actor_;
  Rng rng_;
  std::string agentId_;
  bool eval_ = false, throttle_ = true, publishTransitions_ = true, logEpisodes_ = false;
  int64_t warmupSteps_ = 0;

  ros::Subscriber obsSub_, progressSub_;
  ros::Publisher actionPub_, summaryPub_, transitionPub_;
  ros::ServiceServer weightsSrv_;
  ros::WallTimer retryTimer_;

  // The previous observation (for the transition) and the action taken on it.
  bool haveLast_ = false, acted_ = false, pending_ = false;
  uint64_t lastEpisode_ = 0;
  uint32_t lastStep_ = 0;
  std::vector<float> lastObs_, lastAction_;
  Action lastActionMsg_;
  QuantileSummary summary_;

  bool haveProgress_ = false;
  Progress progress_;
  int64_t seq_ = 0;         // transitions published
  int64_t lastAckSeq_ = 0;  // the learner's last_seq entry for this agent
  bool listed_ = false;     // whether the latest progress message lists this agent
  double episodeReturn_ = 0;
  RefusalLog obsRefusals_, weightRefusals_;
};

}  // namespace nodes
}  // namespace e2dc
