#include "agent_node.h"

#include <stdexcept>

#include "conversions.h"
#include "e2dc/Action.h"
#include "e2dc/QuantileSummary.h"
#include "e2dc/Transition.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace nodes {

AgentNode::AgentNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  std::string error;
  require(loadSettings(pnh_, train::kAgentNode, &settings_, &error), error);
  setThreads(static_cast<int>(settings_.agent.actorThreads));
  try {
    loop_ = std::make_unique<train::AgentLoop>(settings_);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  logEpisodes_ = train::resolve(settings_.agent.logEpisodes, loop_->eval());
  Key key;
  bool haveKey = false;
  require(loadKey(settings_, "agent_node", &key, &haveKey, &error), error);
  if (haveKey) loop_->setKey(key);
  std::string weightsFrom;
  require(loop_->loadInitialWeights(&weightsFrom, &error), error);
  if (!weightsFrom.empty())
    ROS_INFO("agent_node: weights version %lu from %s",
             static_cast<unsigned long>(loop_->actor().version()), weightsFrom.c_str());

  agentId_ = ros::this_node::getNamespace();
  const auto noDelay = ros::TransportHints().tcpNoDelay();
  actionPub_ = nh_.advertise<Action>("action", 10);
  summaryPub_ = nh_.advertise<QuantileSummary>("quantiles", 10);
  connectLearner();
  weightsSrv_ = nh_.advertiseService("set_weights", &AgentNode::onSetWeights, this);
  obsSub_ = nh_.subscribe("observation", 10, &AgentNode::onObservation, this, noDelay);
  if (!loop_->eval() && settings_.agent.pullTimeout > 0) startPull();
  // Picks up a held action when the allowance or the learner's subscription changed silently.
  retryTimer_ =
      nh_.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) { tryAct(); });
  const rl::ActorConfig& ac = settings_.actor;
  ROS_INFO("agent_node %s: variant %s, obs %d, act %d, %s%s, warm-up %ld, weights version %lu",
           agentId_.c_str(), rl::variantName(settings_.learner.variant).c_str(),
           settings_.learner.obsDim, settings_.learner.actDim,
           loop_->eval() ? (settings_.agent.evalCandidates ? "eval, best of L samples by selection"
                                                           : "deterministic (eval)")
           : rl::scoresCandidates(ac.selection)
               ? ("L candidates scored by " + rl::selectionName(ac.selection)).c_str()
               : "one policy sample",
           loop_->throttled() ? ", throttled by the learner" : "",
           static_cast<long>(loop_->eval() ? 0 : settings_.loop.warmupSteps),
           static_cast<unsigned long>(loop_->actor().version()));
  diagnostics_ = std::make_unique<AgentDiagnostics>(nh_, pnh_, *loop_, settings_.health);
  reconfigure_ = std::make_unique<AgentReconfigure>(pnh_, loop_.get(), agentId_, [this] {
    logEpisodes_ = train::resolve(settings_.agent.logEpisodes, loop_->eval());
    connectLearner();
  });
}

void AgentNode::connectLearner() {
  const std::string& learnerNs = settings_.agent.learnerNs;
  if (loop_->publishesTransitions() && !transitionPub_)
    transitionPub_ = nh_.advertise<Transition>(ros::names::append(learnerNs, "transitions"), 1000);
  if (loop_->throttled() && !progressSub_)
    progressSub_ = nh_.subscribe(ros::names::append(learnerNs, "progress"), 10,
                                 &AgentNode::onProgress, this, ros::TransportHints().tcpNoDelay());
}

void AgentNode::onObservation(const Observation::ConstPtr& msg) {
  diagnostics_->onObservation();
  train::ObservationView o;
  o.episode = msg->episode;
  o.step = msg->step;
  o.obs = msg->observation.data();
  o.obsSize = msg->observation.size();
  o.applied = msg->applied_action.data();
  o.appliedSize = msg->applied_action.size();
  o.reward = msg->reward;
  o.terminal = msg->terminal;
  o.truncated = msg->truncated;
  std::string why;
  const train::ObservationResult r = loop_->onObservation(o, &why);
  if (r.refused) {
    if (obsRefusals_.count())
      ROS_WARN("agent_node %s: refusing observation episode %lu step %u: %s (%ld refused so far)",
               agentId_.c_str(), static_cast<unsigned long>(msg->episode), msg->step, why.c_str(),
               static_cast<long>(obsRefusals_.total()));
    return;
  }
  if (r.resent) {
    // Answer again if we already did (the action may have been lost): the same Action message,
    // decision stamp included; its summary went out with the decision.
    if (loop_->lastAction()) actionPub_.publish(lastAction_);
  }
  if (r.transition) {
    Transition m;
    transitionToMessage(loop_->transition(), agentId_, ros::Time::now(), &m);
    if (loop_->authenticated()) {
      const Tag tag = loop_->signTransition(messageToTransition(m, 0));
      m.mac.assign(tag.begin(), tag.end());
    }
    transitionPub_.publish(m);
  }
  if (r.episodeEnded && logEpisodes_)
    ROS_INFO("agent_node %s: episode %lu return %.2f in %u steps%s", agentId_.c_str(),
             static_cast<unsigned long>(msg->episode), r.episodeReturn, msg->step,
             msg->terminal ? "" : " (time limit)");
  tryAct();
}

void AgentNode::onProgress(const Progress::ConstPtr& msg) {
  train::LearnerProgress p;
  p.updates = msg->updates;
  p.transitions = msg->transitions;
  p.allowed = msg->allowed_transitions;
  p.newcomerAllowed = msg->newcomer_allowed;
  p.received = ros::WallTime::now().toSec();
  for (size_t i = 0; i < msg->agents.size() && i < msg->last_seq.size(); ++i) {
    if (msg->agents[i] == agentId_) {
      p.listed = true;
      p.lastSeq = msg->last_seq[i];
      if (i < msg->allowed.size()) p.agentAllowed = msg->allowed[i];
    }
  }
  loop_->onProgress(p);
  tryAct();
}

void AgentNode::tryAct() {
  const bool listening = !loop_->publishesTransitions() || transitionPub_.getNumSubscribers() > 0;
  const ros::WallTime start = ros::WallTime::now();
  const train::ActionRecord* a = loop_->act(listening);
  diagnostics_->afterTry(a != nullptr, start);
  if (a) publishAction(*a);
}

void AgentNode::publishAction(const train::ActionRecord& a) {
  Action& m = lastAction_;
  m.header.stamp = ros::Time::now();
  m.episode = a.episode;
  m.step = a.step;
  m.policy_version = a.policyVersion;
  m.random = a.random;
  m.action = a.action;
  actionPub_.publish(m);
  // A warm-up action has no decision of the actor behind it to summarize.
  if (!a.decision || summaryPub_.getNumSubscribers() == 0) return;
  QuantileSummary s;
  s.header.stamp = m.header.stamp;
  s.episode = a.episode;
  s.step = a.step;
  s.policy_version = a.policyVersion;
  s.random = a.random;
  decisionToSummary(*a.decision, &s);
  summaryPub_.publish(s);
}

bool AgentNode::onSetWeights(SetWeights::Request& req, SetWeights::Response& res) {
  rl::WeightSnapshot snap;
  std::string why;
  res.accepted = requestToSnapshot(req, &snap, &why) &&
                 loop_->acceptWeights(snap, req.run_id, req.mac.data(), req.mac.size(), &why);
  res.reason = res.accepted ? "" : why;
  res.version = loop_->actor().version();
  if (!res.accepted && weightRefusals_.count())
    ROS_WARN("agent_node %s: refusing weights version %lu: %s (%ld refused so far)",
             agentId_.c_str(), static_cast<unsigned long>(req.version), why.c_str(),
             static_cast<long>(weightRefusals_.total()));
  return true;
}

AgentNode::~AgentNode() {
  // A pull still waiting on a hung learner holds only its own state.
  if (pullThread_.joinable()) pullThread_.detach();
}

void AgentNode::startPull() {
  pull_ = std::make_shared<Pull>();
  const std::string name = ros::names::append(settings_.agent.learnerNs, "get_weights");
  const double timeout = settings_.agent.pullTimeout;
  std::shared_ptr<Pull> pull = pull_;
  pullThread_ = std::thread([pull, name, timeout]() {
    GetWeights srv;
    const bool called =
        ros::service::waitForService(name, ros::Duration(timeout)) && ros::service::call(name, srv);
    std::lock_guard<std::mutex> lock(pull->mutex);
    pull->srv = srv;
    pull->called = called;
    pull->done = true;
  });
  pullTimer_ = nh_.createWallTimer(ros::WallDuration(0.05),
                                   [this](const ros::WallTimerEvent&) { takePulled(); });
}

void AgentNode::takePulled() {
  GetWeights srv;
  {
    std::lock_guard<std::mutex> lock(pull_->mutex);
    if (!pull_->done) return;
    if (!pull_->called) {
      ROS_INFO(
          "agent_node %s: no current weights from the learner (not running yet?); waiting "
          "for its pushes",
          agentId_.c_str());
      pullTimer_.stop();
      return;
    }
    srv = pull_->srv;
  }
  pullTimer_.stop();
  if (!srv.response.available) return;  // the learner has not updated yet: nothing to take
  rl::WeightSnapshot snap;
  std::string why;
  const GetWeights::Response& r = srv.response;
  if (messageToSnapshot(r, &snap, &why) &&
      loop_->acceptWeights(snap, r.run_id, r.mac.data(), r.mac.size(), &why))
    ROS_INFO("agent_node %s: took the learner's current weights, version %lu of run %lu",
             agentId_.c_str(), static_cast<unsigned long>(r.version),
             static_cast<unsigned long>(r.run_id));
  else
    ROS_WARN("agent_node %s: refusing the learner's current weights: %s", agentId_.c_str(),
             why.c_str());
}

}  // namespace nodes
}  // namespace e2dc
