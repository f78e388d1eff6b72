#include "agent_reconfigure.h"

#include <cstdio>

namespace e2dc {
namespace nodes {

namespace {

std::string actingText(const train::AgentLoop& loop) {
  const rl::ActorConfig& c = loop.actor().config();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s mode, selection %s, ucb_lambda %g, risk_level %g",
                loop.eval() ? "eval" : "train", rl::selectionName(c.selection).c_str(), c.lambda,
                c.riskLevel);
  return buf;
}

}  // namespace

AgentReconfigure::AgentReconfigure(ros::NodeHandle pnh, train::AgentLoop* loop,
                                   const std::string& agentId, std::function<void()> onModeChange)
    : loop_(loop), agentId_(agentId), onModeChange_(std::move(onModeChange)), server_(mutex_, pnh) {
  // The server read the private parameters, with the .cfg's defaults for the missing ones (a
  // variant's selection: sample among them): the agent's own values replace all of them first.
  server_.updateConfig(current());
  server_.setCallback([this](AgentConfig& c, uint32_t level) { onRequest(c, level); });
}

AgentConfig AgentReconfigure::current() const {
  const rl::ActorConfig& a = loop_->actor().config();
  AgentConfig c;
  c.selection = rl::selectionName(a.selection);
  c.ucb_lambda = a.lambda;
  c.risk_level = a.riskLevel;
  c.agent_mode = loop_->eval() ? "eval" : "train";
  return c;
}

void AgentReconfigure::onRequest(AgentConfig& config, uint32_t /*level*/) {
  const AgentConfig now = current();
  rl::Selection selection = rl::Selection::kUcb;
  std::string error;
  if (!rl::parseSelection(config.selection, &selection))
    error = "selection = '" + config.selection + "' is not one of sample | ucb | mean | cvar";
  else if (config.agent_mode != "train" && config.agent_mode != "eval")
    error = "agent_mode = '" + config.agent_mode + "' is not one of train | eval";
  else
    loop_->actor().setSelection(selection, config.ucb_lambda, config.risk_level,
                                &error);  // checks it all, changes nothing when it refuses
  if (!error.empty()) {
    ROS_WARN("agent_node %s: refusing the reconfiguration: %s (still %s)", agentId_.c_str(),
             error.c_str(), actingText(*loop_).c_str());
    config = now;  // what the server keeps, publishes and answers with
    return;
  }
  const train::AgentMode mode =
      config.agent_mode == "eval" ? train::AgentMode::kEval : train::AgentMode::kTrain;
  const bool modeChanged = mode != loop_->mode();
  if (modeChanged) loop_->setMode(mode);
  if (modeChanged && onModeChange_) onModeChange_();
  const AgentConfig after = current();
  if (after.selection != now.selection || after.ucb_lambda != now.ucb_lambda ||
      after.risk_level != now.risk_level || modeChanged)
    ROS_INFO("agent_node %s: now acting in %s", agentId_.c_str(), actingText(*loop_).c_str());
  config = after;
}

}  // namespace nodes
}  // namespace e2dc
