// Writes the learner's checkpoint set (checkpoint_set.h: the checkpoint and its two companions,
// replaced as a set), either blocking (write) or beside training (start, then poll busy() and
// call finish()). Either way the learner's state is captured on the calling thread (megabytes:
// tens of ms); a background write then freezes the replay buffer, so that the writer's own thread
// streams the file from the ring itself, never copying it. Meanwhile updates go on sampling the
// frozen ring and new transitions wait on its side list of at most sideCapacity transitions,
// which joins the ring when the write completes (complete() or finish()). The price: transitions
// that arrive during a save are sampled only after it. The writer's thread reads only what was
// captured and the frozen ring; the training thread leaves both alone until it joins it.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/train/checkpoint_set.h"

namespace e2dc {
namespace train {

class CheckpointWriter {
 public:
  static constexpr int64_t kSideListBytes = int64_t(64) << 20;
  // The side list a background write gives the replay buffer: kSideListBytes of transitions of
  // these sizes, at most the buffer's capacity, at least one.
  static int64_t sideCapacityFor(int obsDim, int actDim, int64_t replayCapacity);

  // `path` may be empty (then every write is refused); `replay` outlives the writer.
  CheckpointWriter(std::string path, rl::ReplayBuffer* replay, int64_t sideCapacity);
  ~CheckpointWriter();  // completes a write in progress (waits for it, thaws the buffer)
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  const std::string& path() const { return path_; }

  // Writes learner (with the caller's block, rl::captureCheckpoint) and the replay buffer now.
  // A background write still pending is completed first, its outcome booked (call finish()
  // before to hear how it went). False with *error naming the file and the reason.
  bool write(const rl::Learner<float>& learner, const std::vector<char>& block,
             const CheckpointSummary& summary, std::string* error);
  // The same state captured now and written on the writer's thread. False (nothing started)
  // without a path or while a write is pending; false and counted as a failure when no thread can
  // be started.
  bool start(const rl::Learner<float>& learner, const std::vector<char>& block,
             const CheckpointSummary& summary, std::string* error);
  bool pending() const { return pending_; }  // started, finish() not yet called
  bool busy() const;                         // its thread still running
  // Joins the thread if one runs, thaws the buffer and books the outcome (kept for finish()).
  // Nothing when no write is pending or it completed already. The loop calls it when the side
  // list is full, rather than lose a transition.
  void complete();
  // complete(), then says whether the files were written (*error: which and why). False with
  // *error when no write is pending.
  bool finish(std::string* error);

  // The run resumed from a checkpoint of `updates` updates: it counts as the last one written.
  void resumedFrom(int64_t updates) { writtenUpdates_ = updates; }
  int64_t writtenUpdates() const { return writtenUpdates_; }  // of the last set written (0: none)
  double lastSeconds() const { return lastSeconds_; }         // how long the last one written took
  int64_t failures() const { return failures_; }              // writes that failed

 private:
  void capture(const rl::Learner<float>& learner, const std::vector<char>& block,
               const CheckpointSummary& summary);
  // Counts a write done or failed, and frees what was captured for it.
  void book(bool ok, double seconds);

  std::string path_;
  rl::ReplayBuffer* replay_;
  int64_t sideCapacity_;
  int64_t writtenUpdates_ = 0, failures_ = 0;
  double lastSeconds_ = 0;
  // The write in progress: set before the thread starts, read by it, and not touched by the
  // training thread again until it is joined (the replay buffer is frozen meanwhile).
  rl::CheckpointParts job_;
  CheckpointSummary jobSummary_;
  double jobStarted_ = 0;  // steady-clock seconds
  bool jobOk_ = false;     // the thread's result, its message and how long it took
  std::string jobError_;
  double jobSeconds_ = 0;
  std::thread thread_;
  std::atomic<bool> done_{false};
  bool pending_ = false;    // started; finish() not yet called
  bool completed_ = false;  // joined and booked (by complete() or finish())
};

}  // namespace train
}  // namespace e2dc
