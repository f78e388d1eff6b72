// The learner node's work without ROS, the way AgentLoop is the agent node's: the LearnerLoop
// (learner_loop.h) fed by agents over a network, with what that adds to the single-process loop:
//   intake: a transition far too large for this task is dropped before it can queue (counted
//     from the intake thread), the rest taken by the loop on the training thread, with the
//     transition ledger (transition_ledger.h) counting what a restart lost;
//   weight pushes: to every agent on the schedule's pushes, else to the agents that just joined
//     (LearnerLoop::pushTargets);
//   the checkpoint lifecycle: one written beside training when due and booked when its writer is
//     done, the final one at shutdown, each with the ledger as the loop's caller block;
//   pruning: after the run's first save (periodic or final), the older runs' checkpoints beyond
//     checkpoint_keep removed (run_checkpoints.h);
//   forgetting silent agents, in the loop and the ledger.
// Everything but screen() runs on the training thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/train/learner_loop.h"
#include "e2dc/train/run_checkpoints.h"
#include "e2dc/train/settings.h"
#include "e2dc/train/transition.h"
#include "e2dc/train/transition_ledger.h"

namespace e2dc {
namespace train {

// What became of one transition taken from the queue.
struct Intake {
  bool accepted = false;
  std::string refusal;  // when not accepted: why (LearnerLoop::add)
  int64_t lost = 0;     // accepted after a restart: how many of the agent's this one shows lost
};

// What a pass of pollCheckpoint() did.
struct CheckpointPoll {
  enum class Event { kNone, kStarted, kStartFailed, kWritten, kWriteFailed } event = Event::kNone;
  std::string error;  // kStartFailed, kWriteFailed: why
};

// A line for the log, and how loud.
struct Note {
  enum class Level { kInfo, kWarn } level = Level::kInfo;
  std::string text;
};

class LearnerService {
 public:
  // s: the settings with the plan applied (planCheckpoint); builds the loop (resuming the
  // checkpoint, whose caller block is the ledger, when the plan says so). Null with *error naming
  // the setting or the checkpoint.
  static std::unique_ptr<LearnerService> create(const Settings& s, const CheckpointPlan& plan,
                                                std::string* error);

  LearnerLoop& loop() { return *loop_; }
  const LearnerLoop& loop() const { return *loop_; }
  const TransitionLedger& ledger() const { return ledger_; }
  const CheckpointPlan& plan() const { return plan_; }

  // On the intake thread: whether a transition of these sizes may queue (false, and counted, for
  // one far too large for this task: train::oversized).
  bool screen(const TransitionSizes& sizes);
  uint64_t oversizedDropped() const { return oversizedDropped_.load(); }

  // The loop takes the transition; an accepted one is booked in the ledger.
  Intake take(const TransitionView& t);
  // Forgets the agents silent for agent_timeout, in the loop and the ledger; returns them.
  std::vector<std::string> forgetSilent(double now);

  // Books a background checkpoint whose writer is done, or starts one when it is due.
  CheckpointPoll pollCheckpoint(double now);
  // At shutdown: waits for a background checkpoint still pending (false with *error when it
  // failed), then ...
  bool finishPending(std::string* error);
  // ... writes the final one (blocking). False with *error when it failed.
  bool saveFinal(double now, std::string* error);
  // After a checkpoint written (kWritten, saveFinal): the first time, for a run in the default
  // folder, removes the older runs' sets beyond checkpoint_keep, each path in *removed (false with
  // *error naming a file that could not be removed); nothing on later calls.
  bool pruneOlderRuns(std::vector<std::string>* removed, std::string* error);

  // Where the checkpoint goes, when it is written and how to continue the run, for the log.
  std::vector<Note> describeCheckpoint() const;

 private:
  LearnerService(const Settings& s, const CheckpointPlan& plan);

  Settings settings_;
  CheckpointPlan plan_;
  std::unique_ptr<LearnerLoop> loop_;
  TransitionLedger ledger_;  // the loop's caller block in the checkpoint
  std::atomic<uint64_t> oversizedDropped_{0};
  bool pruned_ = false;  // the older runs were pruned (once, after the run's first save)
};

}  // namespace train
}  // namespace e2dc
