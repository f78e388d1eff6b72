#include "agent_node.h"

#include <fstream>
#include <stdexcept>

#include "conversions.h"
#include "e2dc/rl/checkpoint.h"
#include "e2dc/util/threads.h"
#include "e2dc/rl/weights_file.h"

namespace e2dc {
namespace nodes {

namespace {
bool fileExists(const std::string& path) {
  return std::ifstream(path).good();
}
}  // namespace

AgentNode::AgentNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  std::string error;
  int obsDim = 0, actDim = 0;
  require(loadDims(pnh_, &obsDim, &actDim, &error), error);
  require(loadRlConfig(pnh_, obsDim, actDim, &lc_, &ac_, &error), error);
  const std::string mode = getString(pnh_, "mode", "train");
  require(mode == "train" || mode == "eval",
          pnh_.resolveName("mode") + " = '" + mode + "' is not train or eval");
  eval_ = mode == "eval";
  int64_t index = 0, threads = 1;
  require(getInt(pnh_, "warmup_steps", 10000, 0, INT64_MAX, &warmupSteps_, &error), error);
  require(getInt(pnh_, "actor_index", 0, 0, 1 << 20, &index, &error), error);
  require(getInt(pnh_, "actor_threads", 1, 1, 256, &threads, &error), error);
  require(getBool(pnh_, "throttle", !eval_, &throttle_, &error), error);
  require(getBool(pnh_, "publish_transitions", !eval_, &publishTransitions_, &error), error);
  require(getBool(pnh_, "log_episodes", eval_, &logEpisodes_, &error), error);
  if (eval_) warmupSteps_ = 0;
  setThreads(static_cast<int>(threads));
  actor_ = std::make_unique<rl::Actor>(lc_, ac_);
  // Networks start from the shared seed (version 0 means the same weights as the learner's);
  // the sampling stream differs per actor.
  rng_.reseed(lc_.seed * 0x9E3779B97F4A7C15ULL + 0x1000003ULL * static_cast<uint64_t>(index + 1));
  loadInitialWeights(getString(pnh_, "checkpoint", ""), getString(pnh_, "weights_file", ""));

  agentId_ = ros::this_node::getNamespace();
  const std::string learnerNs = getString(pnh_, "learner_ns", "/learner");
  const auto noDelay = ros::TransportHints().tcpNoDelay();
  actionPub_ = nh_.advertise<Action>("action", 10);
  summaryPub_ = nh_.advertise<QuantileSummary>("quantiles", 10);
  if (publishTransitions_)
    transitionPub_ = nh_.advertise<Transition>(ros::names::append(learnerNs, "transitions"), 1000);
  if (throttle_)
    progressSub_ = nh_.subscribe(ros::names::append(learnerNs, "progress"), 10,
                                 &AgentNode::onProgress, this, noDelay);
  weightsSrv_ = nh_.advertiseService("set_weights", &AgentNode::onSetWeights, this);
  obsSub_ = nh_.subscribe("observation", 10, &AgentNode::onObservation, this, noDelay);
  // Picks up a held action when the allowance or the learner's subscription changed silently.
  retryTimer_ =
      nh_.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) { tryAct(); });
  ROS_INFO("agent_node %s: variant %s, obs %d, act %d, %s%s, warm-up %ld, weights version %lu",
           agentId_.c_str(), rl::variantName(lc_.variant).c_str(), obsDim, actDim,
           eval_ ? "deterministic (eval)" : (ac_.ucb ? "UCB" : "one policy sample"),
           throttle_ ? ", throttled by the learner" : "", static_cast<long>(warmupSteps_),
           static_cast<unsigned long>(actor_->version()));
}

void AgentNode::loadInitialWeights(const std::string& checkpoint, const std::string& weightsFile) {
  std::string path = weightsFile, error;
  if (path.empty() && !checkpoint.empty()) path = checkpoint + ".weights";
  if (path.empty()) return;
  rl::WeightSnapshot snap;
  if (fileExists(path)) {
    require(rl::loadWeightsFile(path, &snap, &error), error);
  } else {
    require(!checkpoint.empty(), "weights file '" + path + "' does not exist");
    // No weights file beside it (e.g. a trainer's checkpoint): the copy at the checkpoint's front.
    require(rl::loadCheckpointWeights(checkpoint, &snap, &error), error);
    path = checkpoint;
  }
  if (snap.version == 0) snap.version = 1;  // version 0 is the initial weights; take it anyway
  require(actor_->loadWeights(snap, &error), path + ": " + error);
  ROS_INFO("agent_node: weights version %lu from %s", static_cast<unsigned long>(snap.version),
           path.c_str());
}

void AgentNode::onObservation(const Observation::ConstPtr& msg) {
  std::string why = checkVector("observation", msg->observation, lc_.obsDim);
  if (why.empty()) why = checkFinite("reward", msg->reward);
  if (!why.empty()) {
    if (obsRefusals_.count())
      ROS_WARN("agent_node %s: refusing observation episode %lu step %u: %s (%ld refused so far)",
               agentId_.c_str(), static_cast<unsigned long>(msg->episode), msg->step, why.c_str(),
               static_cast<long>(obsRefusals_.total()));
    return;
  }
  if (haveLast_ && msg->episode == lastEpisode_ && msg->step == lastStep_) {
    // A resent observation: answer again if we already did (the action may have been lost).
    if (acted_) actionPub_.publish(lastActionMsg_);
    tryAct();
    return;
  }
  const bool applied = checkVector("", msg->applied_action, lc_.actDim).empty();
  const bool continues = haveLast_ && (acted_ || applied) && msg->episode == lastEpisode_ &&
                         msg->step == lastStep_ + 1;
  if (continues) {
    episodeReturn_ += msg->reward;
    if (publishTransitions_) publishTransition(*msg);
  } else if (msg->step == 0) {
    episodeReturn_ = 0;
  }
  if (continues && (msg->terminal || msg->truncated) && logEpisodes_)
    ROS_INFO("agent_node %s: episode %lu return %.2f in %u steps%s", agentId_.c_str(),
             static_cast<unsigned long>(msg->episode), episodeReturn_, msg->step,
             msg->terminal ? "" : " (time limit)");
  haveLast_ = true;
  lastEpisode_ = msg->episode;
  lastStep_ = msg->step;
  lastObs_ = msg->observation;
  acted_ = false;
  // The episode's last observation needs no action: the simulator resets by itself.
  pending_ = !(msg->terminal || msg->truncated);
  tryAct();
}

void AgentNode::publishTransition(const Observation& next) {
  Transition t;
  t.header.stamp = ros::Time::now();
  t.agent = agentId_;
  t.seq = static_cast<uint64_t>(++seq_);
  t.episode = next.episode;
  t.step = next.step;
  t.observation = lastObs_;
  // The simulator says which action it applied (in realtime mode it may not be ours).
  t.action =
      checkVector("", next.applied_action, lc_.actDim).empty() ? next.applied_action : lastAction_;
  t.reward = next.reward;
  t.next_observation = next.observation;
  t.terminal = next.terminal;
  t.truncated = next.truncated;
  t.policy_version = lastActionMsg_.policy_version;
  transitionPub_.publish(t);
}

void AgentNode::onProgress(const Progress::ConstPtr& msg) {
  progress_ = *msg;
  haveProgress_ = true;
  // A learner that does not list us has not heard from us (it just started, or was relaunched and
  // lost what was in flight): nothing of ours is then on its way to it.
  listed_ = false;
  for (size_t i = 0; i < msg->agents.size() && i < msg->last_seq.size(); ++i) {
    if (msg->agents[i] == agentId_) {
      lastAckSeq_ = static_cast<int64_t>(msg->last_seq[i]);
      listed_ = true;
    }
  }
  tryAct();
}

bool AgentNode::mayProceed() const {
  if (!throttle_) return true;
  if (!haveProgress_) return false;  // wait for the learner before collecting anything
  // A transition published before the learner's subscription connects would be lost for good.
  if (publishTransitions_ && transitionPub_.getNumSubscribers() == 0) return false;
  // Transitions on their way to the learner count against the allowance too.
  const int64_t inFlight = listed_ ? std::max<int64_t>(0, seq_ - lastAckSeq_) : 0;
  return static_cast<int64_t>(progress_.transitions) + inFlight <
         static_cast<int64_t>(progress_.allowed_transitions);
}

void AgentNode::tryAct() {
  if (!pending_ || !mayProceed()) return;
  pending_ = false;
  const rl::Decision& d =
      eval_ ? actor_->actDeterministic(lastObs_.data()) : actor_->act(lastObs_.data(), rng_);
  const bool random = seq_ < warmupSteps_;
  Action& a = lastActionMsg_;
  a.header.stamp = ros::Time::now();
  a.episode = lastEpisode_;
  a.step = lastStep_;
  a.policy_version = actor_->version();
  a.random = random;
  if (random) {
    a.action.resize(lc_.actDim);
    for (auto& x : a.action) x = static_cast<float>(rng_.uniform(-1.0, 1.0));
  } else {
    a.action.assign(d.action(), d.action() + lc_.actDim);
  }
  lastAction_ = a.action;
  acted_ = true;
  actionPub_.publish(a);

  summary_.header.stamp = a.header.stamp;
  summary_.episode = lastEpisode_;
  summary_.step = lastStep_;
  summary_.policy_version = a.policy_version;
  summary_.ucb = !eval_ && ac_.ucb;
  summary_.random = random;
  decisionToSummary(d, ac_.lambda, &summary_);
  summaryPub_.publish(summary_);
}

bool AgentNode::onSetWeights(SetWeights::Request& req, SetWeights::Response& res) {
  rl::WeightSnapshot snap;
  std::string why;
  res.accepted = requestToSnapshot(req, &snap, &why) && actor_->loadWeights(snap, &why);
  res.reason = res.accepted ? "" : why;
  res.version = actor_->version();
  if (!res.accepted && weightRefusals_.count())
    ROS_WARN("agent_node %s: refusing weights version %lu: %s (%ld refused so far)",
             agentId_.c_str(), static_cast<unsigned long>(req.version), why.c_str(),
             static_cast<long>(weightRefusals_.total()));
  return true;
}

}  // namespace nodes
}  // namespace e2dc
