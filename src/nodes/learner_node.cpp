#include "learner_node.h"

#include <ros/callback_queue.h>

#include <cmath>
#include <stdexcept>

#include "conversions.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace nodes {

LearnerNode::LearnerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  std::string error;
  int obsDim = 0, actDim = 0;
  require(loadDims(pnh_, &obsDim, &actDim, &error), error);
  require(loadRlConfig(pnh_, obsDim, actDim, &lc_, &ac_, &error), error);
  int64_t capacity = 0, warmup = 0;
  require(getInt(pnh_, "replay_capacity", 1000000, 1, INT64_MAX, &capacity, &error), error);
  require(getInt(pnh_, "warmup_steps", 10000, 0, INT64_MAX, &warmup, &error), error);
  require(getInt(pnh_, "learning_starts", std::max<int64_t>(warmup, lc_.batchSize), 1, INT64_MAX,
                 &learningStarts_, &error),
          error);
  require(getDouble(pnh_, "updates_per_step", 1.0, 1e-6, 1e6, &ratio_, &error), error);
  require(getInt(pnh_, "push_every", 1000, 1, INT64_MAX, &pushEvery_, &error), error);
  require(getInt(pnh_, "checkpoint_every", 10000, 0, INT64_MAX, &checkpointEvery_, &error), error);
  require(getInt(pnh_, "utd_slack", 10, 1, INT64_MAX, &slack_, &error), error);
  require(getDouble(pnh_, "stats_period", 1.0, 0.01, 3600.0, &statsPeriod_, &error), error);
  require(getDouble(pnh_, "log_period", 5.0, 0.0, 86400.0, &logPeriod_, &error), error);
  bool resume = false;
  require(getBool(pnh_, "resume", false, &resume, &error), error);
  checkpoint_ = getString(pnh_, "checkpoint", "");
  require(!resume || !checkpoint_.empty(), pnh_.resolveName("resume") + " needs ~checkpoint");

  setThreads(lc_.threads);
  learner_ = std::make_unique<rl::Learner<float>>(lc_);
  replay_ = std::make_unique<rl::ReplayBuffer>(obsDim, actDim, capacity);
  replay_->reserveBatch(lc_.batchSize);
  if (resume) this->resume();

  for (const std::string& id : getStringList(pnh_, "agents")) agent(id);
  const uint32_t queue = 10000;  // transitions wait here while an update runs
  transitionSub_ = pnh_.subscribe("transitions", queue, &LearnerNode::onTransition, this,
                                  ros::TransportHints().tcpNoDelay());
  progressPub_ = pnh_.advertise<Progress>("progress", 10, /*latch=*/true);
  statsPub_ = pnh_.advertise<LearnerStats>("stats", 10, /*latch=*/true);
  ROS_INFO(
      "learner_node: variant %s, obs %d, act %d, batch %d, %g updates per transition after %ld, "
      "push every %ld, checkpoint %s every %ld, %d threads",
      rl::variantName(lc_.variant).c_str(), obsDim, actDim, lc_.batchSize, ratio_,
      static_cast<long>(learningStarts_), static_cast<long>(pushEvery_),
      checkpoint_.empty() ? "(none)" : checkpoint_.c_str(), static_cast<long>(checkpointEvery_),
      threads());
}

LearnerNode::Agent& LearnerNode::agent(const std::string& id) {
  auto it = agents_.find(id);
  if (it != agents_.end()) return it->second;
  ROS_INFO("learner_node: agent %s", id.c_str());
  return agents_[id];
}

void LearnerNode::onTransition(const Transition::ConstPtr& m) {
  Agent& a = agent(m->agent);
  a.lastSeq = m->seq;
  progressDirty_ = true;
  std::string why;
  const std::string reward = checkFinite("reward", m->reward);
  if (!reward.empty()) {
    why = reward;  // the buffer would say so too; this names it before any copy
  } else if (replay_->add(m->observation.data(), static_cast<int>(m->observation.size()),
                          m->action.data(), static_cast<int>(m->action.size()), m->reward,
                          m->next_observation.data(), static_cast<int>(m->next_observation.size()),
                          m->terminal, &why)) {
    a.episodeReturn += m->reward;
    if (m->terminal || m->truncated) {
      if (recentReturns_.size() < kRecent)
        recentReturns_.push_back(a.episodeReturn);
      else
        recentReturns_[episodes_ % kRecent] = a.episodeReturn;
      ++episodes_;
      a.episodeReturn = 0;
    }
    return;
  }
  ++refused_;
  if (refusals_.count())
    ROS_WARN("learner_node: refusing transition %lu from %s: %s (%lu refused so far)",
             static_cast<unsigned long>(m->seq), m->agent.c_str(), why.c_str(),
             static_cast<unsigned long>(refused_));
}

bool LearnerNode::mayUpdate() const {
  const int64_t t = replay_->added();
  if (t < learningStarts_ || replay_->size() < lc_.batchSize) return false;
  return static_cast<double>(learner_->updates()) <
         ratio_ * static_cast<double>(t - learningStarts_);
}

uint64_t LearnerNode::allowedTransitions() const {
  return static_cast<uint64_t>(learningStarts_) +
         static_cast<uint64_t>(std::floor(static_cast<double>(learner_->updates()) / ratio_)) +
         static_cast<uint64_t>(slack_);
}

void LearnerNode::update() {
  replay_->sample(lc_.batchSize, learner_->rng(), &batch_);
  last_ = learner_->update(batch_);
  progressDirty_ = true;
  const int64_t u = learner_->updates();
  if (u % pushEvery_ == 0) pushWeights();
  if (checkpointEvery_ > 0 && !checkpoint_.empty() && u % checkpointEvery_ == 0 && saveCheckpoint())
    publishStats();
}

void LearnerNode::publishProgress() {
  Progress p;
  p.header.stamp = ros::Time::now();
  p.updates = static_cast<uint64_t>(learner_->updates());
  p.transitions = static_cast<uint64_t>(replay_->added());
  p.allowed_transitions = allowedTransitions();
  for (const auto& kv : agents_) {
    p.agents.push_back(kv.first);
    p.last_seq.push_back(kv.second.lastSeq);
  }
  progressPub_.publish(p);
  progressDirty_ = false;
}

void LearnerNode::run() {
  lastStats_ = lastLog_ = ros::WallTime::now();
  logUpdates_ = learner_->updates();
  statsUpdates_ = learner_->updates();
  statsTransitions_ = replay_->added();
  if (learner_->updates() > 0) pushWeights();  // a resumed learner's weights, right away
  publishStats();
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  while (ros::ok()) {
    // Take every transition that has arrived; sleep briefly only when there is nothing to do.
    queue->callAvailable(ros::WallDuration(mayUpdate() ? 0.0 : 0.002));
    if (mayUpdate()) update();
    if (progressDirty_) publishProgress();
    if ((ros::WallTime::now() - lastStats_).toSec() >= statsPeriod_) publishStats();
    if (logPeriod_ > 0 && (ros::WallTime::now() - lastLog_).toSec() >= logPeriod_) logProgress();
  }
  if (!checkpoint_.empty()) saveCheckpoint();
}

}  // namespace nodes
}  // namespace e2dc
