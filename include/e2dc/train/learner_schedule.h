// The learner's schedule: when to update, how far the agents may run ahead, and when to push
// weights and write checkpoints. Pure bookkeeping on the loop's counters (no learner, no buffer).
//
// Update-to-data: with t transitions accepted and u updates done, an update is due while
//   t >= learning_starts, the buffer holds a batch, and u < ratio * (t - learning_starts + 1).
// Allowance: the agents may hold learning_starts + floor(u / ratio) + utd_slack transitions in
//   total before the learner must catch up (unbounded with ratio 0); so an agent that stops at the
//   allowance leaves the learner at most utd_slack transitions behind its ratio.
// Pushes: every push_every updates, and at once after a resume (before the first push).
// Checkpoints: by count (checkpoint_every_updates since the last attempt) or by training time
//   (checkpoint_period seconds since the last attempt, or since startClock), and only with updates
//   to save; a failed save counts as an attempt, so it is retried after as long again. With saves
//   by time, the first attempt of a process comes checkpoint_first after startClock (at the first
//   update if that is later), so that a crash soon after learning starts loses little.
#pragma once

#include <cstdint>

#include "e2dc/train/settings.h"

namespace e2dc {
namespace train {

class LearnerSchedule {
 public:
  LearnerSchedule(const LoopSettings& loop, int batchSize);

  int64_t learningStarts() const { return learningStarts_; }
  double ratio() const { return ratio_; }  // updates per transition after learning_starts

  bool updateDue(int64_t transitions, int64_t replaySize, int64_t updates) const;
  uint64_t allowedTransitions(int64_t updates) const;
  // The update-to-data ratio reached: updates / (transitions - learning_starts + 1), 0 before.
  double updateToData(int64_t updates, int64_t transitions) const;

  bool pushDue(int64_t updates) const;
  void markPushed(int64_t updates) { pushedUpdates_ = updates; }
  // The update count of the last push (-1 after a resume, before the first push).
  int64_t lastPushUpdates() const { return pushedUpdates_; }

  // The run resumed from a checkpoint of `updates` updates: it counts as the last checkpoint
  // attempt, and the weights are pushed at once.
  void resumedAt(int64_t updates);
  // Starts the checkpoint clock (seconds on any steady clock; the same clock as later `now`s).
  void startClock(double now) { checkpointTime_ = now; }
  // A checkpoint attempt (written or not) at `updates` updates, at `now`.
  void markCheckpoint(int64_t updates, double now);
  bool checkpointDue(int64_t updates, double now) const;

 private:
  double ratio_;
  int64_t learningStarts_, batchSize_, utdSlack_, pushEvery_, checkpointEvery_;
  double checkpointPeriod_, checkpointFirst_;
  int64_t pushedUpdates_ = 0;
  int64_t attemptUpdates_ = 0;  // of the last checkpoint attempt
  double checkpointTime_ = -1;  // when the last attempt (or the start) happened; -1: not yet
  bool attempted_ = false;      // a checkpoint was tried by this process
};

}  // namespace train
}  // namespace e2dc
