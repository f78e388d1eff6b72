// The agent's run-time knobs through dynamic_reconfigure (cfg/Agent.cfg): selection, ucb_lambda,
// risk_level and agent_mode, the settings table's keys. A change applies between two
// decisions: the server's service runs on the node's one spinner thread (the global queue, like
// onObservation), so it never interleaves with a decision. The server starts from what the agent
// does (its settings), not from the .cfg's defaults. An impossible change (cvar or ucb scoring
// with a scalar critic, a name that is no choice) is refused whole: logged, and the server's
// config put back to what the agent does.
#pragma once

#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>

#include <boost/thread/recursive_mutex.hpp>
#include <functional>
#include <string>

#include "e2dc/AgentConfig.h"
#include "e2dc/train/agent_loop.h"

namespace e2dc {
namespace nodes {

class AgentReconfigure {
 public:
  // `onModeChange` runs after agent_mode changed (the node connects to the learner if needed).
  AgentReconfigure(ros::NodeHandle pnh, train::AgentLoop* loop, const std::string& agentId,
                   std::function<void()> onModeChange);

 private:
  void onRequest(AgentConfig& config, uint32_t level);
  // What the agent does now, as the server's config.
  AgentConfig current() const;

  train::AgentLoop* loop_;
  std::string agentId_;
  std::function<void()> onModeChange_;
  boost::recursive_mutex mutex_;  // the server's; given so that updateConfig() cannot deadlock
  dynamic_reconfigure::Server<AgentConfig> server_;
};

}  // namespace nodes
}  // namespace e2dc
