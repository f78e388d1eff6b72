#include "learner_node.h"

#include <ros/callback_queue.h>

#include <stdexcept>

#include "conversions.h"
#include "e2dc/LearnerStats.h"
#include "e2dc/Progress.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace nodes {

LearnerNode::LearnerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  std::string error;
  require(loadSettings(pnh_, train::kLearnerNode, &settings_, &error), error);
  std::vector<char> extra;  // the node keeps nothing of its own in the checkpoint
  loop_ = train::LearnerLoop::create(settings_, &extra, &error);
  require(loop_ != nullptr, settings_.loop.resume ? "cannot resume: " + error : error);
  if (settings_.loop.resume) {
    const train::LoopStats s = loop_->stats();
    ROS_INFO("learner_node: resumed from %s: %ld updates, %ld transitions in replay (%ld ever)",
             settings_.loop.checkpoint.c_str(), static_cast<long>(s.updates),
             static_cast<long>(s.replaySize), static_cast<long>(s.transitions));
  }
  pusher_ = std::make_unique<WeightPusher>(nh_, settings_.learnerNode.pushTimeout);
  for (const std::string& id : splitNames(settings_.learnerNode.agents))
    loop_->addKnownAgent(id, ros::WallTime::now().toSec());
  const uint32_t queue = 10000;  // transitions wait here while an update runs
  transitionSub_ = pnh_.subscribe("transitions", queue, &LearnerNode::onTransition, this,
                                  ros::TransportHints().tcpNoDelay());
  progressPub_ = pnh_.advertise<Progress>("progress", 10, /*latch=*/true);
  statsPub_ = pnh_.advertise<LearnerStats>("stats", 10, /*latch=*/true);
  const rl::LearnerConfig& lc = settings_.learner;
  const train::LoopSettings& ls = settings_.loop;
  ROS_INFO(
      "learner_node: variant %s, obs %d, act %d, batch %d, %g updates per transition after %ld, "
      "push every %ld, checkpoint %s every %ld updates / %g s, %d threads",
      rl::variantName(lc.variant).c_str(), lc.obsDim, lc.actDim, lc.batchSize, ls.updatesPerStep,
      static_cast<long>(loop_->stats().learningStarts), static_cast<long>(ls.pushEvery),
      ls.checkpoint.empty() ? "(none)" : ls.checkpoint.c_str(),
      static_cast<long>(ls.checkpointEveryUpdates), ls.checkpointPeriod, threads());
}

void LearnerNode::onTransition(const Transition::ConstPtr& m) {
  train::TransitionView t;
  t.agent = &m->agent;
  t.seq = m->seq;
  t.obs = m->observation.data();
  t.obsSize = m->observation.size();
  t.action = m->action.data();
  t.actionSize = m->action.size();
  t.reward = m->reward;
  t.nextObs = m->next_observation.data();
  t.nextObsSize = m->next_observation.size();
  t.terminal = m->terminal;
  t.truncated = m->truncated;
  t.now = ros::WallTime::now().toSec();
  progressDirty_ = true;
  std::string why;
  if (loop_->add(t, &why)) return;
  if (refusals_.count())
    ROS_WARN("learner_node: refusing transition %lu from %s: %s (%ld refused so far)",
             static_cast<unsigned long>(m->seq), m->agent.c_str(), why.c_str(),
             static_cast<long>(loop_->stats().refused));
}

void LearnerNode::publishProgress() {
  Progress p;
  p.header.stamp = ros::Time::now();
  p.updates = static_cast<uint64_t>(loop_->learner().updates());
  p.transitions = static_cast<uint64_t>(loop_->replay().added());
  p.allowed_transitions = loop_->allowedTransitions();
  for (const auto& kv : loop_->agents()) {
    p.agents.push_back(kv.first);
    p.last_seq.push_back(kv.second.lastSeq);
    p.allowed.push_back(loop_->agentAllowed(kv.first));
  }
  progressPub_.publish(p);
  progressDirty_ = false;
}

bool LearnerNode::run() {
  for (const std::string& note : loop_->startNotes()) ROS_WARN("learner_node: %s", note.c_str());
  lastStats_ = lastLog_ = lastHousekeeping_ = ros::WallTime::now();
  loop_->startClock(lastStats_.toSec());
  logUpdates_ = statsUpdates_ = loop_->learner().updates();
  statsTransitions_ = loop_->replay().added();
  publishStats();
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  while (ros::ok()) {
    // Take every transition that has arrived; sleep briefly only when there is nothing to do.
    queue->callAvailable(ros::WallDuration(loop_->updateDue() ? 0.0 : 0.002));
    if (loop_->updateDue()) {
      loop_->update();
      progressDirty_ = true;
    }
    if (loop_->pushDue() && loop_->learner().updates() > 0) pushWeights();
    const ros::WallTime now = ros::WallTime::now();
    loop_->tick(now.toSec());
    pollCheckpoint(now);
    if (progressDirty_) publishProgress();
    if ((now - lastStats_).toSec() >= settings_.learnerNode.statsPeriod) publishStats();
    if ((now - lastHousekeeping_).toSec() >= 1.0) housekeeping(now);
    if (settings_.learnerNode.logPeriod > 0 &&
        (now - lastLog_).toSec() >= settings_.learnerNode.logPeriod)
      logProgress();
  }
  const bool saved = settings_.loop.checkpoint.empty() || finalCheckpoint();
  pusher_.reset();
  return saved;
}

void LearnerNode::housekeeping(const ros::WallTime& now) {
  lastHousekeeping_ = now;
  for (const std::string& gone : loop_->forgetSilent(now.toSec())) {
    pusher_->forget(gone);
    ROS_INFO("learner_node: forgetting agent %s (silent for %g s)", gone.c_str(),
             settings_.loop.agentTimeout);
    progressDirty_ = true;
  }
  pusher_->checkTimeouts();
}

}  // namespace nodes
}  // namespace e2dc
