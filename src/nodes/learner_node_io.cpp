// What leaves the learner node: statistics, weight pushes and the checkpoints' log.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstring>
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
  s.dropped = service_->oversizedDropped() + inbox_->dropped();
  s.episodes = static_cast<uint64_t>(st.episodes);
  s.recent_return = st.recentReturn;
  s.checkpoint = settings_.loop.checkpoint;
  s.checkpoint_updates = static_cast<uint64_t>(st.checkpointUpdates);
  s.resumed = st.resumed;
  s.resumed_updates = static_cast<uint64_t>(st.resumedUpdates);
  s.resumed_replay_size = static_cast<uint64_t>(st.resumedReplaySize);
  s.resumes = static_cast<uint64_t>(service_->ledger().resumes());
  s.lost = static_cast<uint64_t>(service_->ledger().lost());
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
  const std::vector<std::string> agents = loop_->pushTargets();
  if (agents.empty()) return;
  const auto request = weightsRequest();
  for (const std::string& agent : agents) pusher_->push(agent, request);
}

std::shared_ptr<const SetWeights::Request> LearnerNode::weightsRequest() {
  auto request = std::make_shared<SetWeights::Request>();
  const rl::WeightSnapshot snap = loop_->learner().snapshot();
  snapshotToRequest(snap, request.get());
  request->run_id = loop_->runId();
  const Tag tag = loop_->signWeights(snap);
  if (loop_->authenticated()) request->mac.assign(tag.begin(), tag.end());
  pushedVersion_ = request->version;
  return request;
}

void LearnerNode::pollCheckpoint(const ros::WallTime& now) {
  using Event = train::CheckpointPoll::Event;
  const train::CheckpointPoll poll = service_->pollCheckpoint(now.toSec());
  switch (poll.event) {
    case Event::kNone:
    case Event::kStarted:
      return;
    case Event::kStartFailed:
      ROS_ERROR("learner_node: checkpoint not started: %s", poll.error.c_str());
      return;
    case Event::kWriteFailed:
      ROS_ERROR("learner_node: checkpoint not written: %s", poll.error.c_str());
      return;
    case Event::kWritten:
      break;
  }
  const train::LoopStats st = loop_->stats();
  ROS_INFO("learner_node: checkpoint %s at %ld updates, written in %.2f s beside training",
           settings_.loop.checkpoint.c_str(), static_cast<long>(st.checkpointUpdates),
           st.checkpointSeconds);
  publishStats();
  std::vector<std::string> removed;
  std::string error;
  if (!service_->pruneOlderRuns(&removed, &error))
    ROS_ERROR("learner_node: removing older runs' checkpoints: %s", error.c_str());
  for (const std::string& f : removed)
    ROS_INFO("learner_node: removed %s (checkpoint_keep: the newest %ld runs of %s stay)",
             f.c_str(), static_cast<long>(settings_.loop.checkpointKeep),
             service_->plan().stem.c_str());
}

namespace {

// roslaunch stops a node with SIGINT, then SIGTERM after 15 s, then SIGKILL 2 s later. While the
// shutdown checkpoints are written, SIGTERM prints why the node is slow and what survives instead
// of killing it (the save goes on until SIGKILL); nothing can report SIGKILL itself. A signal
// handler may only write(2), so the message is formatted beforehand into the buffer not in use
// and then published by an atomic index (the handler may run on any thread).
char gTermNote[2][1024];
size_t gTermNoteLength[2] = {0, 0};
std::atomic<int> gTermNoteIndex{0};

extern "C" void noteTermDuringSave(int) {
  const int i = gTermNoteIndex.load();
  const ssize_t written = ::write(2, gTermNote[i], gTermNoteLength[i]);
  (void)written;
}

class TermNote {
 public:
  TermNote() {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = noteTermDuringSave;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGTERM, &sa, &previous_);
  }
  ~TermNote() { sigaction(SIGTERM, &previous_, nullptr); }
  void say(const std::string& text) {
    const int next = 1 - gTermNoteIndex.load();
    gTermNoteLength[next] = std::min(text.size(), sizeof(gTermNote[next]));
    std::memcpy(gTermNote[next], text.data(), gTermNoteLength[next]);
    gTermNoteIndex.store(next);
  }

 private:
  struct sigaction previous_;
};

// After SIGINT roscpp has shut down and rosconsole prints nothing more (a failed final save used
// to leave no trace), so the shutdown checkpoint reports on stderr itself, in rosconsole's form;
// roslaunch keeps it in the node's log or shows it.
void shutdownLog(const char* level, const char* format, ...) __attribute__((format(printf, 2, 3)));
void shutdownLog(const char* level, const char* format, ...) {
  char text[2048];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  std::fprintf(stderr, "[%s] [%.9f]: %s\n", level, ros::WallTime::now().toSec(), text);
}

}  // namespace

bool LearnerNode::finalCheckpoint() {
  const std::string& path = settings_.loop.checkpoint;
  std::string error;
  TermNote note;
  if (loop_->checkpointPending()) {
    note.say("learner_node: SIGTERM while finishing the checkpoint " + path +
             " begun beside training; still writing. If it is killed, the one before it stays "
             "whole\n");
    shutdownLog(" INFO", "learner_node: waiting for the checkpoint being written beside training");
    if (!service_->finishPending(&error))
      shutdownLog("ERROR", "learner_node: checkpoint not written: %s", error.c_str());
  }
  const train::LoopStats st = loop_->stats();
  shutdownLog(
      " INFO",
      "learner_node: writing the final checkpoint %s (%ld updates, %ld transitions in replay)",
      path.c_str(), static_cast<long>(st.updates), static_cast<long>(st.replaySize));
  constexpr double kRoslaunchGrace = 15;  // s from SIGINT to SIGTERM
  if (st.checkpointSeconds > 0.5 * kRoslaunchGrace)
    shutdownLog(
        " WARN",
        "learner_node: the last checkpoint took %.1f s; roslaunch kills a node %g s after SIGINT, "
        "so this one may be cut off (the one of %ld updates then stays whole)",
        st.checkpointSeconds, kRoslaunchGrace, static_cast<long>(st.checkpointUpdates));
  const std::string kept =
      st.checkpointUpdates > 0
          ? "the previous checkpoint (" + std::to_string(st.checkpointUpdates) +
                " updates) stays whole and the " +
                std::to_string(st.updates - st.checkpointUpdates) + " updates since are lost"
          : "no checkpoint of this run is on disk";
  note.say("learner_node: SIGTERM while writing the final checkpoint " + path +
           "; still writing. If it is killed, " + kept + "\n");
  if (!service_->saveFinal(ros::WallTime::now().toSec(), &error)) {
    shutdownLog("ERROR", "learner_node: final checkpoint not written: %s", error.c_str());
    return false;
  }
  shutdownLog(" INFO", "learner_node: final checkpoint %s at %ld updates, written in %.2f s",
              path.c_str(), static_cast<long>(st.updates), loop_->stats().checkpointSeconds);
  std::vector<std::string> removed;
  if (!service_->pruneOlderRuns(&removed, &error))
    shutdownLog("ERROR", "learner_node: removing older runs' checkpoints: %s", error.c_str());
  for (const std::string& f : removed)
    shutdownLog(" INFO", "learner_node: removed %s (checkpoint_keep: the newest %ld runs stay)",
                f.c_str(), static_cast<long>(settings_.loop.checkpointKeep));
  return true;
}

}  // namespace nodes
}  // namespace e2dc
