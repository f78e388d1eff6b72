// The learner side of training, without ROS: the replay buffer and the learner, fed through
// add() and stepped by update() when the schedule says; e2dc_train and learner_node both run it,
// the node only turning messages into calls. It composes three parts, each in its own file:
//   LearnerSchedule (learner_schedule.h): when to update (the update-to-data ratio), the allowance
//     that throttles the agents, when to push weights and when to write checkpoints;
//   AgentRegistry (agent_registry.h): the agents known, admission (max_agents, fair_share) and
//     forgetting the silent ones;
//   CheckpointWriter (checkpoint_writer.h): the checkpoint set, written blocking or beside
//     training from a frozen replay buffer.
// What stays here: authentication (a transition's MAC with the stack's key), the checks of what
// arrives, episode statistics, and the loop's block in the checkpoint (counters, recent returns,
// the caller's block).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/train/agent_registry.h"
#include "e2dc/train/checkpoint_set.h"
#include "e2dc/train/checkpoint_writer.h"
#include "e2dc/train/learner_schedule.h"
#include "e2dc/train/settings.h"
#include "e2dc/train/transition.h"
#include "e2dc/util/hmac.h"

namespace e2dc {
namespace train {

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

  // Builds the learner and the buffer; with s.loop.resume, loads the checkpoint (its caller
  // block goes to *extra). Null with *error for bad settings, a checkpoint that does not load, an
  // existing checkpoint with resume and overwrite false, or a checkpoint directory that does not
  // take a file (checkpoint_set.h's prepareCheckpointPath). What it cleaned up or repaired on the
  // way (stale temporaries, companions rewritten) is in startNotes(), for the caller to log.
  static std::unique_ptr<LearnerLoop> create(const Settings& s, std::vector<char>* extra,
                                             std::string* error);
  ~LearnerLoop();  // waits for a checkpoint being written
  const std::vector<std::string>& startNotes() const { return notes_; }

  // Takes one transition, in these steps: in authenticated mode its MAC is checked first; then
  // its values (finite reward, sizes within bounds), then the agent's admission (max_agents,
  // fair_share), then the buffer stores it (checking sizes and values), and last the agent's
  // record and the episode statistics are booked. A refusal at any step stores nothing, is
  // counted, and says why in *error. While a background checkpoint runs and the side list is
  // full, it first waits for the writer (counted in LoopStats::checkpointWaits).
  bool add(const TransitionView& t, std::string* error);

  // Authenticated mode: transitions need the key's MAC, and pushes carry one.
  void setKey(const Key& key);
  bool authenticated() const { return mac_ != nullptr; }
  // This learner process's run id (random, never 0): agents order versions per run.
  uint64_t runId() const { return runId_; }
  // The MAC of a push of snap from this run (zeros without a key).
  Tag signWeights(const rl::WeightSnapshot& snap);

  // The schedule (learner_schedule.h) on the loop's counters.
  bool updateDue() const;
  // One gradient step on a batch drawn with the learner's generator: sampleBatch(), then
  // updateOnBatch(), the halves a caller that times them calls itself.
  const rl::UpdateStats& update();
  void sampleBatch();
  const rl::UpdateStats& updateOnBatch();
  uint64_t allowedTransitions() const;
  // The agents (agent_registry.h).
  uint64_t agentAllowed(const std::string& id) const { return agents_.allowed(id); }
  void agentAllowances(std::vector<uint64_t>* out) const { agents_.allowances(out); }
  uint64_t newcomerAllowance() const { return agents_.newcomerAllowance(); }
  void addKnownAgent(const std::string& id, double now) { agents_.addKnown(id, now); }
  // Advances the clock that says which agents are live (arrivals advance it too).
  void tick(double now) { agents_.tick(now); }
  std::vector<std::string> forgetSilent(double now) { return agents_.forgetSilent(now); }
  // The agents that became known by a transition since the last call: they should get the
  // current weights now rather than at the next periodic push (a resumed learner's agents, a
  // new agent joining a long run).
  std::vector<std::string> takeJoined() { return agents_.takeJoined(); }

  // A weight push is due every push_every updates (and at once after a resume).
  bool pushDue() const;
  // The agents to push the current weights to now, none before the first update: every agent
  // when a push is due (marked pushed, and the joined are taken with it), else the agents that
  // just joined (takeJoined).
  std::vector<std::string> pushTargets();
  void markPushed() { schedule_.markPushed(learner_->updates()); }
  // The update count of the last markPushed() (-1 after a resume, before the first push): it
  // changes with every push, which is how the node's diagnostics see one.
  int64_t lastPushUpdates() const { return schedule_.lastPushUpdates(); }

  // Starts the checkpoint clock (seconds on any steady clock; the same clock as later `now`s).
  void startClock(double now) { schedule_.startClock(now); }
  // The schedule's checkpoint rule, with a checkpoint path and never while one is being written.
  bool checkpointDue(double now) const;
  // The checkpoint, `<path>.weights` and a `<path>.yaml` summary; `extra` is the caller's block.
  // Blocking; a background save still pending is finished first (call finishCheckpoint before to
  // hear how it went). False with *error naming the file and the reason.
  bool saveCheckpoint(const std::vector<char>& extra, double now, std::string* error);
  // The same state captured now and written beside training (checkpoint_writer.h). False
  // (nothing started) without a checkpoint path or while one is pending.
  bool startCheckpoint(const std::vector<char>& extra, double now, std::string* error);
  bool checkpointPending() const { return writer_->pending(); }  // started, not yet finished
  bool checkpointBusy() const { return writer_->busy(); }        // its writer still running
  // Waits for the writer if it still runs, merges the side list into the ring and says whether the
  // files were written (*error: which and why). False with *error when none is pending.
  bool finishCheckpoint(std::string* error) { return writer_->finish(error); }

  LoopStats stats() const;
  const std::map<std::string, AgentRecord>& agents() const { return agents_.agents(); }
  const rl::UpdateStats& lastUpdate() const { return last_; }
  rl::Learner<float>& learner() { return *learner_; }
  const rl::Learner<float>& learner() const { return *learner_; }
  rl::ReplayBuffer& replay() { return *replay_; }
  const Settings& settings() const { return settings_; }

 private:
  explicit LearnerLoop(const Settings& s);
  // The steps of add().
  bool authentic(const TransitionView& t) const;
  std::string checkValues(const TransitionView& t) const;
  bool store(const TransitionView& t, std::string* why);
  void countEpisode(AgentRecord* agent, const TransitionView& t);
  bool refuse(const std::string& why, std::string* error);
  // The loop's block in the checkpoint (counters, recent returns, the caller's block), and back.
  std::vector<char> checkpointBlock(const std::vector<char>& extra) const;
  bool readCheckpointBlock(const std::vector<char>& block, std::vector<char>* extra);
  CheckpointSummary summary() const;

  Settings settings_;
  LearnerSchedule schedule_;
  AgentRegistry agents_;
  std::unique_ptr<rl::Learner<float>> learner_;
  std::unique_ptr<rl::ReplayBuffer> replay_;
  std::unique_ptr<CheckpointWriter> writer_;  // after replay_: destroyed (joined) before it
  rl::Batch<float> batch_;
  rl::UpdateStats last_;
  int64_t refused_ = 0, episodes_ = 0, overShare_ = 0, unauthenticated_ = 0;
  int64_t checkpointWaits_ = 0;
  std::vector<double> recent_;  // ring of the last kRecentEpisodes returns
  std::unique_ptr<Hmac> mac_;
  uint64_t runId_ = 0;
  std::vector<std::string> notes_;
  bool resumed_ = false;
  int64_t resumedUpdates_ = 0, resumedReplay_ = 0;
};

}  // namespace train
}  // namespace e2dc
