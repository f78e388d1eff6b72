// What leaves the learner node: statistics, weight pushes and checkpoints (and resuming from one).
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "conversions.h"
#include "e2dc/LearnerStats.h"
#include "e2dc/SetWeights.h"
#include "learner_node.h"

namespace e2dc {
namespace nodes {

void LearnerNode::publishStats() {
  const ros::WallTime now = ros::WallTime::now();
  const double dt = std::max(1e-9, (now - lastStats_).toSec());
  const train::LoopStats st = loop_->stats();
  const rl::UpdateStats& last = loop_->lastUpdate();
  LearnerStats s;
  s.header.stamp = ros::Time::now();
  s.updates = static_cast<uint64_t>(st.updates);
  s.transitions = static_cast<uint64_t>(st.transitions);
  s.refused = static_cast<uint64_t>(st.refused);
  s.replay_size = static_cast<uint64_t>(st.replaySize);
  s.replay_capacity = static_cast<uint64_t>(st.replayCapacity);
  s.learning_starts = static_cast<uint64_t>(st.learningStarts);
  s.update_to_data = st.updateToData;
  s.update_to_data_target = st.updateToDataTarget;
  s.updates_per_second = (st.updates - statsUpdates_) / dt;
  s.transitions_per_second = (st.transitions - statsTransitions_) / dt;
  s.critic1_loss = last.criticLoss[0];
  s.critic2_loss = last.criticLoss[1];
  s.policy_loss = last.policyLoss;
  s.alpha_loss = last.alphaLoss;
  s.alpha = st.updates > 0 ? last.alpha : loop_->learner().alpha();
  s.log_prob = last.logProb;
  s.q = last.q;
  s.z_std = last.zStd;
  s.agents = static_cast<uint32_t>(loop_->agents().size());
  s.weights_version = pushedVersion_;
  const PushCounts pc = pusher_->counts();
  s.weight_pushes = pc.accepted;
  s.weight_push_failures = pc.refused + pc.failed + pc.timedOut;
  s.weight_push_timeouts = pc.timedOut;
  s.run_id = loop_->runId();
  s.authenticated = loop_->authenticated();
  s.unauthenticated = static_cast<uint64_t>(st.unauthenticated);
  s.over_share = static_cast<uint64_t>(st.overShare);
  s.dropped = oversize_.load() + inbox_->dropped();
  s.episodes = static_cast<uint64_t>(st.episodes);
  s.recent_return = st.recentReturn;
  s.checkpoint = settings_.loop.checkpoint;
  s.checkpoint_updates = static_cast<uint64_t>(st.checkpointUpdates);
  s.resumed = st.resumed;
  s.resumed_updates = static_cast<uint64_t>(st.resumedUpdates);
  s.resumed_replay_size = static_cast<uint64_t>(st.resumedReplaySize);
  statsPub_.publish(s);
  lastStats_ = now;
  statsUpdates_ = st.updates;
  statsTransitions_ = st.transitions;
}

void LearnerNode::logProgress() {
  const ros::WallTime now = ros::WallTime::now();
  const double dt = std::max(1e-9, (now - lastLog_).toSec());
  const train::LoopStats st = loop_->stats();
  const rl::UpdateStats& last = loop_->lastUpdate();
  ROS_INFO(
      "learner: %ld updates (%.0f/s) | %ld transitions, replay %ld | update/data %.3f | "
      "%ld episodes, return %.1f (last %d) | critic %.4f %.4f | policy %.3f | alpha %.4f | "
      "Z std %.3f | weights v%lu",
      static_cast<long>(st.updates), (st.updates - logUpdates_) / dt,
      static_cast<long>(st.transitions), static_cast<long>(st.replaySize), st.updateToData,
      static_cast<long>(st.episodes), st.recentReturn, st.recentEpisodes, last.criticLoss[0],
      last.criticLoss[1], last.policyLoss, st.updates > 0 ? last.alpha : loop_->learner().alpha(),
      last.zStd, static_cast<unsigned long>(pushedVersion_));
  lastLog_ = now;
  logUpdates_ = st.updates;
}

void LearnerNode::pushWeights() {
  loop_->markPushed();
  if (loop_->agents().empty()) return;
  auto request = std::make_shared<SetWeights::Request>();
  const rl::WeightSnapshot snap = loop_->learner().snapshot();
  snapshotToRequest(snap, request.get());
  request->run_id = loop_->runId();
  const Tag tag = loop_->signWeights(snap);
  if (loop_->authenticated()) request->mac.assign(tag.begin(), tag.end());
  pushedVersion_ = request->version;
  for (const auto& kv : loop_->agents()) pusher_->push(kv.first, request);
}

bool LearnerNode::saveCheckpoint() {
  std::string error;
  if (!loop_->saveCheckpoint({}, ros::WallTime::now().toSec(), &error)) {
    ROS_ERROR("learner_node: checkpoint not written: %s", error.c_str());
    return false;
  }
  ROS_INFO("learner_node: checkpoint %s at %ld updates, %ld transitions in replay",
           settings_.loop.checkpoint.c_str(), static_cast<long>(loop_->learner().updates()),
           static_cast<long>(loop_->replay().size()));
  return true;
}

}  // namespace nodes
}  // namespace e2dc
