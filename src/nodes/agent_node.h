// The agent node: train::AgentLoop (the E2DC actor, warm-up, transitions, the throttle) between
// a simulator and the learner; this file only converts messages.
//   on `observation`: publish the transition from the previous observation to the learner, then
//   act when the throttle allows: publish `action` and, for a decision of the actor (not a warm-up
//   action), `quantiles`.
//   `set_weights`: new weights, checked whole by the actor and swapped in between two decisions.
//   <learner_ns>/progress: the learner's allowance, which the throttle holds the agent to.
//   /diagnostics (agent_diagnostics.h) and dynamic_reconfigure's ~set_parameters
//   (agent_reconfigure.h: selection, ucb_lambda, risk_level, agent_mode).
// Everything runs on one spinner thread, so a weights swap can never interleave with a decision.
#pragma once

#include <ros/ros.h>

#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "agent_diagnostics.h"
#include "agent_reconfigure.h"
#include "e2dc/Action.h"
#include "e2dc/GetWeights.h"
#include "e2dc/Observation.h"
#include "e2dc/Progress.h"
#include "e2dc/SetWeights.h"
#include "e2dc/train/agent_loop.h"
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
  // Acts on the pending observation if there is one and the learner allows it.
  void tryAct();
  // The transition topic and the learner's progress, when this agent's mode needs them (at
  // start, and after a switch to train mode).
  void connectLearner();
  // Publishes a new decision's Action (kept in lastAction_ for resends) and its summary.
  void publishAction(const train::ActionRecord& a);
  // Asks the learner for its current weights off the spinner thread (a restarted agent should not
  // act on stale or initial weights until the next push); the answer is taken on the spinner.
  void startPull();
  void takePulled();

  ros::NodeHandle nh_, pnh_;
  Action lastAction_;
  train::Settings settings_;
  std::unique_ptr<train::AgentLoop> loop_;
  std::string agentId_;
  bool logEpisodes_ = false;

  ros::Subscriber obsSub_, progressSub_;
  ros::Publisher actionPub_, summaryPub_, transitionPub_;
  ros::ServiceServer weightsSrv_;
  ros::WallTimer retryTimer_;
  RefusalLog obsRefusals_, weightRefusals_;
  struct Pull {
    std::mutex mutex;
    bool done = false;
    GetWeights srv;
    bool called = false;
  };
  std::shared_ptr<Pull> pull_;
  std::thread pullThread_;
  ros::WallTimer pullTimer_;

 public:
  ~AgentNode();
  std::unique_ptr<AgentDiagnostics> diagnostics_;  // /diagnostics
  std::unique_ptr<AgentReconfigure> reconfigure_;  // dynamic_reconfigure: the acting knobs
};

}  // namespace nodes
}  // namespace e2dc
