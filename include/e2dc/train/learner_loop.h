// The learner side of training, without ROS: the replay buffer, the learner, the update-to-data
// schedule and the allowance that throttles the agents, warm-up, per-agent bookkeeping, episode
// statistics, and the checkpoint with its companion files. e2dc_train and learner_node both run
// it; the node only turns messages into calls.
//
// Schedule: with t transitions accepted and u updates done, an update is due while
//   t >= learning_starts, the buffer holds a batch, and u < ratio * (t - learning_starts + 1).
// The agents may hold `allowedTransitions()` in total before the learner must catch up:
//   learning_starts + floor(u / ratio) + utd_slack   (unbounded with ratio 0).
// With fair_share, no agent runs more than share_slack transitions ahead of the slowest agent
// heard from in the last half second (counted from when each joined): a flooding agent thus takes
// no more than a live agent's share of the buffer and of the allowance, and a dead agent holds
// nobody back for more than half a second. The price: the agents collect at the pace of the slowest
// live one (fair_share: false for trusted agents of very different speeds). agentAllowed() is the
// seq an agent may publish up to.
// Agents are known only by an accepted transition (or the `agents` setting), at most max_agents
// of them, and forgotten after agent_timeout seconds of silence.
//
// Checkpoints (train/checkpoint_set.h: the checkpoint and its two companions, replaced as a set)
// are written either blocking (saveCheckpoint: the trainer, and learner_node at shutdown) or
// beside training (startCheckpoint, then poll checkpointBusy and call finishCheckpoint): the
// learner's state is captured on the calling thread (megabytes: tens of ms) and the replay
// buffer frozen, so that a thread of the loop's own streams the file from the ring itself, never
// copying it. Meanwhile updates go on sampling the frozen ring, and new transitions wait on its
// side list of at most kSideListBytes (and at most replay_capacity transitions), which joins the
// ring at finishCheckpoint; were it to fill, add() waits for the writer first (counted in
// LoopStats::checkpointWaits) rather than lose a transition. The price: transitions that arrive
// during a save are sampled only after it.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/train/checkpoint_set.h"
#include "e2dc/train/settings.h"
#include "e2dc/train/transition.h"
#include "e2dc/util/hmac.h"

namespace e2dc {
namespace train {

struct AgentRecord {
  uint64_t lastSeq = 0;      // the highest seq accepted from it
  uint64_t accepted = 0;     // its transitions in the buffer, ever
  double episodeReturn = 0;  // of its current episode
  int64_t count = 0;         // accepted since it joined, levelled on joining (fair_share)
  double lastHeard = 0;      // when its last transition was accepted
  bool configured = false;   // named by the `agents` setting: never forgotten
};

struct LoopStats {
  int64_t updates = 0, transitions = 0, refused = 0, replaySize = 0, replayCapacity = 0;
  int64_t learningStarts = 0, episodes = 0;
  int64_t overShare = 0;  // refused for running ahead of the others (of `refused`; fair_share)
  int64_t unauthenticated = 0;  // refused for a missing or wrong MAC (of `refused`)
  double updateToData = 0, updateToDataTarget = 0;
  double recentReturn = 0;  // mean of the last kRecentEpisodes episode returns (0 if none)
  int recentEpisodes = 0;
  int64_t checkpointUpdates = 0;   // updates in the last checkpoint written (0: none)
  bool checkpointBusy = false;     // a background checkpoint is being written
  int64_t checkpointFailures = 0;  // saves that failed (each reported by its call)
  int64_t checkpointWaits = 0;     // times add() waited for a save (the side list was full)
  double checkpointSeconds = 0;    // how long the last checkpoint written took (0: none yet)
  bool resumed = false;
  int64_t resumedUpdates = 0, resumedReplaySize = 0;
};

class LearnerLoop {
 public:
  static constexpr int kRecentEpisodes = 20;
  static constexpr int64_t kSideListBytes = int64_t(64) << 20;

  // Builds the learner and the buffer; with s.loop.resume, loads the checkpoint (its caller
  // block goes to *extra). Null with *error for bad settings, a checkpoint that does not load, an
  // existing checkpoint with resume and overwrite false, or a checkpoint directory that does not
  // take a file (checkpoint_set.h's prepareCheckpointPath). What it cleaned up or repaired on the
  // way (stale temporaries, companions rewritten) is in startNotes(), for the caller to log.
  static std::unique_ptr<LearnerLoop> create(const Settings& s, std::vector<char>* extra,
                                             std::string* error);
  ~LearnerLoop();  // waits for a checkpoint being written
  const std::vector<std::string>& startNotes() const { return notes_; }

  // Refuses wrong sizes and non-finite values (counted, nothing stored) with *error saying why;
  // in authenticated mode also a transition without the key's MAC, before anything else.
  bool add(const TransitionView& t, std::string* error);

  // Authenticated mode: transitions need the key's MAC, and pushes carry one.
  void setKey(const Key& key);
  bool authenticated() const { return mac_ != nullptr; }
  // This learner process's run id (random, never 0): agents order versions per run.
  uint64_t runId() const { return runId_; }
  // The MAC of a push of snap from this run (zeros without a key).
  Tag signWeights(const rl::WeightSnapshot& snap);

  bool updateDue() const;
  // One gradient step on a batch drawn with the learner's generator.
  const rl::UpdateStats& update();
  uint64_t allowedTransitions() const;
  // The seq an agent may publish up to under fair_share (the largest uint64 when it is alone or
  // fair_share is off: then the global allowance alone applies).
  uint64_t agentAllowed(const std::string& id) const;
  // agentAllowed() of every agent, in agents() order, in one pass.
  void agentAllowances(std::vector<uint64_t>* out) const;

  // An agent to push weights to before it is heard from (the `agents` setting).
  void addKnownAgent(const std::string& id, double now);
  // Advances the clock that says which agents are live (arrivals advance it too).
  void tick(double now) { clock_ = std::max(clock_, now); }
  // Forgets the agents silent for agent_timeout seconds; returns their names.
  std::vector<std::string> forgetSilent(double now);

  // A weight push is due every push_every updates (and at once after a resume).
  bool pushDue() const;
  void markPushed() { pushedUpdates_ = learner_->updates(); }
  // The agents that became known by a transition since the last call: they should get the
  // current weights now rather than at the next periodic push (a resumed learner's agents, a
  // new agent joining a long run).
  std::vector<std::string> takeJoined() { return std::move(joined_); }
  // The update count of the last markPushed() (-1 after a resume, before the first push): it
  // changes with every push, which is how the node's diagnostics see one.
  int64_t lastPushUpdates() const { return pushedUpdates_; }

  // Starts the checkpoint clock (seconds on any steady clock; the same clock as later `now`s).
  void startClock(double now) { checkpointTime_ = now; }
  // By count (checkpoint_every_updates) or by training time since the last attempt (seconds;
  // the first attempt of this process checkpoint_first after startClock); never while a
  // checkpoint is being written. A failed save is retried after as long again.
  bool checkpointDue(double now) const;
  // The checkpoint, `<path>.weights` and a `<path>.yaml` summary; `extra` is the caller's block.
  // Blocking; a background save still pending is finished first (call finishCheckpoint before to
  // hear how it went). False with *error naming the file and the reason.
  bool saveCheckpoint(const std::vector<char>& extra, double now, std::string* error);
  // The same state captured now and written on another thread (see the top of this file). False
  // (nothing started) without a checkpoint path or while one is pending.
  bool startCheckpoint(const std::vector<char>& extra, double now, std::string* error);
  bool checkpointPending() const { return pending_; }  // started, not yet finished
  bool checkpointBusy() const;                         // its writer still running
  // Waits for the writer if it still runs, merges the side list into the ring and says whether the
  // files were written (*error: which and why). False with *error when none is pending.
  bool finishCheckpoint(std::string* error);

  LoopStats stats() const;
  const std::map<std::string, AgentRecord>& agents() const { return agents_; }
  const rl::UpdateStats& lastUpdate() const { return last_; }
  rl::Learner<float>& learner() { return *learner_; }
  const rl::Learner<float>& learner() const { return *learner_; }
  rl::ReplayBuffer& replay() { return *replay_; }
  const Settings& settings() const { return settings_; }

 private:
  LearnerLoop() = default;
  // The least count among the live agents other than *except (-1: none).
  int64_t leastActiveCount(const std::string* except) const;
  uint64_t allowedGiven(const AgentRecord& a, int64_t leastOfOthers) const;
  // The state to write: the learner and the loop's block, and the summary's numbers.
  void captureCheckpoint(const std::vector<char>& extra, double now);
  // Joins the writer (if any runs), thaws the buffer and books the outcome.
  void completeCheckpoint();
  // Counts a save written or failed, and frees what was captured for it.
  void bookOutcome(bool ok, double seconds);
  CheckpointSummary summary() const;

  Settings settings_;
  int64_t learningStarts_ = 0;
  std::unique_ptr<rl::Learner<float>> learner_;
  std::unique_ptr<rl::ReplayBuffer> replay_;
  rl::Batch<float> batch_;
  rl::UpdateStats last_;
  std::map<std::string, AgentRecord> agents_;
  int64_t refused_ = 0, episodes_ = 0, overShare_ = 0;
  std::vector<double> recent_;  // ring of the last kRecentEpisodes returns
  static constexpr double kIdleSeconds = 0.5;
  double clock_ = 0;  // the latest arrival time seen
  std::unique_ptr<Hmac> mac_;
  uint64_t runId_ = 0;
  int64_t unauthenticated_ = 0;
  int64_t pushedUpdates_ = 0;
  std::vector<std::string> joined_;
  int64_t checkpointUpdates_ = 0;  // of the last checkpoint written
  int64_t attemptUpdates_ = 0;     // of the last one tried
  double checkpointTime_ = -1;     // when the last attempt (or the start) happened; -1: not yet
  bool attempted_ = false;         // a save was tried by this process
  int64_t checkpointFailures_ = 0, checkpointWaits_ = 0;
  double checkpointSeconds_ = 0;
  std::vector<std::string> notes_;
  int64_t sideCapacity_ = 0;  // transitions
  // The checkpoint being written: set before the writer starts, read by it, and not touched by
  // the training thread again until it is joined (the replay buffer is frozen meanwhile).
  rl::CheckpointParts job_;
  CheckpointSummary jobSummary_;
  double jobStarted_ = 0;  // steady-clock seconds
  bool jobOk_ = false;     // the writer's result, its message and how long it took
  std::string jobError_;
  double jobSeconds_ = 0;
  std::thread writer_;
  std::atomic<bool> writerDone_{false};
  bool pending_ = false;    // started; finishCheckpoint not yet called
  bool completed_ = false;  // joined and booked (by finishCheckpoint or a full side list)
  bool resumed_ = false;
  int64_t resumedUpdates_ = 0, resumedReplay_ = 0;
};

}  // namespace train
}  // namespace e2dc
