// What leaves the learner node: statistics, weight pushes and checkpoints (and resuming from one).
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "conversions.h"
#include "e2dc/SetWeights.h"
#include "e2dc/rl/checkpoint.h"
#include "e2dc/util/binary_io.h"
#include "learner_node.h"
#include "e2dc/rl/weights_file.h"

namespace e2dc {
namespace nodes {

namespace {
constexpr uint32_t kExtraTag = 0x4c4e4f44;  // "DONL": the learner node's block in a checkpoint
}

void LearnerNode::publishStats() {
  const ros::WallTime now = ros::WallTime::now();
  const double dt = std::max(1e-9, (now - lastStats_).toSec());
  const int64_t u = learner_->updates(), t = replay_->added();
  LearnerStats s;
  s.header.stamp = ros::Time::now();
  s.updates = static_cast<uint64_t>(u);
  s.transitions = static_cast<uint64_t>(t);
  s.refused = refused_;
  s.replay_size = static_cast<uint64_t>(replay_->size());
  s.replay_capacity = static_cast<uint64_t>(replay_->capacity());
  s.learning_starts = static_cast<uint64_t>(learningStarts_);
  s.update_to_data = t > learningStarts_ ? static_cast<double>(u) / (t - learningStarts_) : 0.0;
  s.update_to_data_target = ratio_;
  s.updates_per_second = (u - statsUpdates_) / dt;
  s.transitions_per_second = (t - statsTransitions_) / dt;
  s.critic1_loss = last_.criticLoss[0];
  s.critic2_loss = last_.criticLoss[1];
  s.policy_loss = last_.policyLoss;
  s.alpha_loss = last_.alphaLoss;
  s.alpha = u > 0 ? last_.alpha : learner_->alpha();
  s.log_prob = last_.logProb;
  s.q = last_.q;
  s.z_std = last_.zStd;
  s.agents = static_cast<uint32_t>(agents_.size());
  s.weights_version = pushedVersion_;
  s.weight_pushes = pushes_;
  s.weight_push_failures = pushFailures_;
  s.episodes = episodes_;
  s.recent_return = recentReturn();
  s.checkpoint = checkpoint_;
  s.checkpoint_updates = checkpointUpdates_;
  s.resumed = resumed_;
  s.resumed_updates = resumedUpdates_;
  s.resumed_replay_size = resumedReplay_;
  statsPub_.publish(s);
  lastStats_ = now;
  statsUpdates_ = u;
  statsTransitions_ = t;
}

double LearnerNode::recentReturn() const {
  double sum = 0;
  for (double r : recentReturns_) sum += r;
  return recentReturns_.empty() ? 0.0 : sum / recentReturns_.size();
}

void LearnerNode::logProgress() {
  const ros::WallTime now = ros::WallTime::now();
  const double dt = std::max(1e-9, (now - lastLog_).toSec());
  const int64_t u = learner_->updates(), t = replay_->added();
  const double utd = t > learningStarts_ ? static_cast<double>(u) / (t - learningStarts_) : 0.0;
  ROS_INFO(
      "learner: %ld updates (%.0f/s) | %ld transitions, replay %ld | update/data %.3f | "
      "%lu episodes, return %.1f (last %zu) | critic %.4f %.4f | policy %.3f | alpha %.4f | "
      "Z std %.3f | weights v%lu",
      static_cast<long>(u), (u - logUpdates_) / dt, static_cast<long>(t),
      static_cast<long>(replay_->size()), utd, static_cast<unsigned long>(episodes_),
      recentReturn(), recentReturns_.size(), last_.criticLoss[0], last_.criticLoss[1],
      last_.policyLoss, u > 0 ? last_.alpha : learner_->alpha(), last_.zStd,
      static_cast<unsigned long>(pushedVersion_));
  lastLog_ = now;
  logUpdates_ = u;
}

void LearnerNode::pushWeights() {
  if (agents_.empty()) return;
  SetWeights srv;
  snapshotToRequest(learner_->snapshot(), &srv.request);
  pushedVersion_ = srv.request.version;
  for (auto& kv : agents_) {
    Agent& a = kv.second;
    const std::string name = ros::names::append(kv.first, "set_weights");
    // A persistent connection per agent, remade when the agent went away.
    if (!a.client.isValid()) a.client = nh_.serviceClient<SetWeights>(name, /*persistent=*/true);
    std::string why;
    if (!a.client.call(srv)) {
      a.client.shutdown();
      why = "the call to " + name + " failed (is the agent running?)";
    } else if (!srv.response.accepted) {
      why = srv.response.reason;
    }
    if (why.empty()) {
      ++pushes_;
      continue;
    }
    ++pushFailures_;
    if (pushRefusals_.count())
      ROS_WARN("learner_node: weights version %lu not taken by %s: %s",
               static_cast<unsigned long>(srv.request.version), kv.first.c_str(), why.c_str());
  }
}

bool LearnerNode::saveCheckpoint() {
  ByteWriter extra;
  extra.put<uint32_t>(kExtraTag);
  extra.put<uint64_t>(refused_);
  std::string error;
  const rl::WeightSnapshot snap = learner_->snapshot();
  if (!rl::saveCheckpoint(checkpoint_, *learner_, *replay_, extra.bytes(), &error) ||
      !rl::saveWeightsFile(checkpoint_ + ".weights", snap, &error)) {
    ROS_ERROR("learner_node: checkpoint not written: %s", error.c_str());
    return false;
  }
  // A readable summary beside it, in the flat YAML of config/.
  const std::string info = checkpoint_ + ".yaml", tmp = info + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "# e2dc learner checkpoint " << checkpoint_ << "\n"
        << "variant: " << rl::variantName(lc_.variant) << "\n"
        << "updates: " << learner_->updates() << "\n"
        << "transitions: " << replay_->added() << "\n"
        << "replay_size: " << replay_->size() << "\n"
        << "refused: " << refused_ << "\n";
  }
  std::rename(tmp.c_str(), info.c_str());
  checkpointUpdates_ = static_cast<uint64_t>(learner_->updates());
  ROS_INFO("learner_node: checkpoint %s at %ld updates, %ld transitions in replay",
           checkpoint_.c_str(), static_cast<long>(learner_->updates()),
           static_cast<long>(replay_->size()));
  return true;
}

void LearnerNode::resume() {
  std::vector<char> extra;
  std::string error;
  if (!rl::loadCheckpoint(checkpoint_, learner_.get(), replay_.get(), &extra, &error))
    throw std::runtime_error("cannot resume: " + error);
  ByteReader r(extra.data(), extra.size());
  uint32_t tag = 0;
  uint64_t refused = 0;
  if (r.get(&tag) && tag == kExtraTag && r.get(&refused)) refused_ = refused;
  resumed_ = true;
  resumedUpdates_ = checkpointUpdates_ = static_cast<uint64_t>(learner_->updates());
  resumedReplay_ = static_cast<uint64_t>(replay_->size());
  ROS_INFO("learner_node: resumed from %s: %ld updates, %ld transitions in replay (%ld ever)",
           checkpoint_.c_str(), static_cast<long>(learner_->updates()),
           static_cast<long>(replay_->size()), static_cast<long>(replay_->added()));
}

}  // namespace nodes
}  // namespace e2dc
