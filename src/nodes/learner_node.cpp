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
  train::CheckpointPlan plan;
  require(train::planCheckpoint(&settings_, &plan, &error), error);
  for (const std::string& note : plan.notes) ROS_INFO("learner_node: %s", note.c_str());
  service_ = train::LearnerService::create(settings_, plan, &error);
  require(service_ != nullptr, error);
  loop_ = &service_->loop();
  Key key;
  bool haveKey = false;
  require(loadKey(settings_, "learner_node", &key, &haveKey, &error), error);
  if (haveKey) loop_->setKey(key);
  if (settings_.loop.resume) {
    const train::LoopStats s = loop_->stats();
    ROS_INFO("learner_node: resumed from %s: %ld updates, %ld transitions in replay (%ld ever)",
             settings_.loop.checkpoint.c_str(), static_cast<long>(s.updates),
             static_cast<long>(s.replaySize), static_cast<long>(s.transitions));
  }
  pusher_ = std::make_unique<WeightPusher>(nh_, settings_.learnerNode.pushTimeout);
  for (const std::string& id : splitNames(settings_.learnerNode.agents))
    loop_->addKnownAgent(id, ros::WallTime::now().toSec());
  inbox_ = std::make_unique<ByteBoundedQueue<Transition::ConstPtr>>(
      static_cast<size_t>(settings_.learnerNode.transitionQueueBytes));
  ros::SubscribeOptions so = ros::SubscribeOptions::create<Transition>(
      "transitions", 10000, [this](const Transition::ConstPtr& m) { onTransitionIntake(m); },
      ros::VoidPtr(), &intakeQueue_);
  so.transport_hints = ros::TransportHints().tcpNoDelay();
  transitionSub_ = pnh_.subscribe(so);
  intakeSpinner_ = std::make_unique<ros::AsyncSpinner>(1, &intakeQueue_);
  intakeSpinner_->start();
  getWeightsSrv_ = pnh_.advertiseService("get_weights", &LearnerNode::onGetWeights, this);
  progressPub_ = pnh_.advertise<Progress>("progress", 10, /*latch=*/true);
  statsPub_ = pnh_.advertise<LearnerStats>("stats", 10, /*latch=*/true);
  const rl::LearnerConfig& lc = settings_.learner;
  const train::LoopSettings& ls = settings_.loop;
  ROS_INFO(
      "learner_node: variant %s, obs %d, act %d, batch %d, %g updates per transition after %ld, "
      "push every %ld, checkpoint %s every %ld updates / %g s, %d threads, run id %lu, %s",
      rl::variantName(lc.variant).c_str(), lc.obsDim, lc.actDim, lc.batchSize, ls.updatesPerStep,
      static_cast<long>(loop_->stats().learningStarts), static_cast<long>(ls.pushEvery),
      ls.checkpoint.empty() ? "(none)" : ls.checkpoint.c_str(),
      static_cast<long>(ls.checkpointEveryUpdates), ls.checkpointPeriod, threads(),
      static_cast<unsigned long>(loop_->runId()),
      loop_->authenticated() ? "authenticated" : "UNAUTHENTICATED");
  for (const train::Note& note : service_->describeCheckpoint()) {
    if (note.level == train::Note::Level::kWarn)
      ROS_WARN("learner_node: %s", note.text.c_str());
    else
      ROS_INFO("learner_node: %s", note.text.c_str());
  }
  diagnostics_ = std::make_unique<LearnerDiagnostics>(nh_, pnh_, *loop_);
}

void LearnerNode::onTransitionIntake(const Transition::ConstPtr& m) {
  // Far too large to be one of this task's transitions: dropped here, before it can queue (a
  // slightly wrong size goes on to be refused, with its reason, by the loop).
  const train::TransitionSizes sizes = sizesOf(*m);
  if (!service_->screen(sizes)) {
    ROS_WARN_THROTTLE(5,
                      "learner_node: dropping oversized transitions (%lu so far; obs %zu, "
                      "action %zu values from %.64s)",
                      static_cast<unsigned long>(service_->oversizedDropped()),
                      m->observation.size(), m->action.size(), m->agent.c_str());
    return;
  }
  if (!inbox_->push(m, train::queuedBytes(sizes, sizeof(Transition))))
    ROS_WARN_THROTTLE(5, "learner_node: the transition queue is full (%ld bytes): dropped %lu",
                      static_cast<long>(settings_.learnerNode.transitionQueueBytes),
                      static_cast<unsigned long>(inbox_->dropped()));
}

void LearnerNode::onTransition(const Transition::ConstPtr& m) {
  progressDirty_ = true;
  const train::Intake in = service_->take(messageToTransition(*m, ros::WallTime::now().toSec()));
  if (in.accepted) {
    if (in.lost > 0)
      ROS_INFO(
          "learner_node: %s is back at seq %lu: %ld of its transitions were lost in the restart "
          "(%ld lost in restarts so far)",
          m->agent.c_str(), static_cast<unsigned long>(m->seq), static_cast<long>(in.lost),
          static_cast<long>(service_->ledger().lost()));
    return;
  }
  if (refusals_.count())
    ROS_WARN("learner_node: refusing transition %lu from %s: %s (%ld refused so far)",
             static_cast<unsigned long>(m->seq), m->agent.c_str(), in.refusal.c_str(),
             static_cast<long>(loop_->stats().refused));
}

bool LearnerNode::onGetWeights(GetWeights::Request&, GetWeights::Response& res) {
  // Runs on the training thread (between updates), like every callback here.
  res.available = loop_->learner().updates() > 0;
  if (!res.available) return true;
  const rl::WeightSnapshot snap = loop_->learner().snapshot();
  snapshotToMessage(snap, &res);
  res.run_id = loop_->runId();
  const Tag tag = loop_->signWeights(snap);
  if (loop_->authenticated()) res.mac.assign(tag.begin(), tag.end());
  return true;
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
  }
  loop_->agentAllowances(&p.allowed);
  p.newcomer_allowed = loop_->newcomerAllowance();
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
    for (Transition::ConstPtr m; inbox_->pop(&m);) onTransition(m);
    if (loop_->updateDue()) {
      loop_->update();
      progressDirty_ = true;
    }
    pushWeights();
    const ros::WallTime now = ros::WallTime::now();
    loop_->tick(now.toSec());
    diagnostics_->observe(*loop_, now);
    pollCheckpoint(now);
    if (progressDirty_) publishProgress();
    if ((now - lastStats_).toSec() >= settings_.learnerNode.statsPeriod) publishStats();
    if ((now - lastHousekeeping_).toSec() >= 0.25) housekeeping(now);
    if (settings_.learnerNode.logPeriod > 0 &&
        (now - lastLog_).toSec() >= settings_.learnerNode.logPeriod)
      logProgress();
  }
  intakeSpinner_->stop();
  for (Transition::ConstPtr m; inbox_->pop(&m);) onTransition(m);
  const bool saved = settings_.loop.checkpoint.empty() || finalCheckpoint();
  pusher_.reset();
  return saved;
}

void LearnerNode::housekeeping(const ros::WallTime& now) {
  lastHousekeeping_ = now;
  // fair_share's per-agent limits change as agents fall silent, with no update or transition to
  // say so: an agent held by a silent one learns it is free here.
  progressDirty_ = true;
  for (const std::string& gone : service_->forgetSilent(now.toSec())) {
    pusher_->forget(gone);
    ROS_INFO("learner_node: forgetting agent %s (silent for %g s)", gone.c_str(),
             settings_.loop.agentTimeout);
    progressDirty_ = true;
  }
  pusher_->checkTimeouts();
}

}  // namespace nodes
}  // namespace e2dc
