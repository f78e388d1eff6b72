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
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/train/settings.h"
#include "e2dc/util/hmac.h"

namespace e2dc {
namespace train {

// One transition as it arrives (views into the caller's arrays).
struct TransitionView {
  const std::string* agent = nullptr;
  uint64_t seq = 0;
  const float* obs = nullptr;
  size_t obsSize = 0;
  const float* action = nullptr;
  size_t actionSize = 0;
  double reward = 0;
  const float* nextObs = nullptr;
  size_t nextObsSize = 0;
  bool terminal = false, truncated = false;
  double now = 0;  // arrival time, seconds on the loop's clock
  // What the MAC covers besides the above (authenticated mode), and the MAC.
  uint64_t episode = 0, policyVersion = 0, stampNs = 0;
  uint32_t step = 0;
  const uint8_t* mac = nullptr;
  size_t macSize = 0;
};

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
  int64_t checkpointUpdates = 0;  // updates in the last checkpoint written (0: none)
  bool resumed = false;
  int64_t resumedUpdates = 0, resumedReplaySize = 0;
};

class LearnerLoop {
 public:
  static constexpr int kRecentEpisodes = 20;

  // Builds the learner and the buffer; with s.loop.resume, loads the checkpoint (its caller
  // block goes to *extra). Null with *error for bad settings or a checkpoint that does not load.
  static std::unique_ptr<LearnerLoop> create(const Settings& s, std::vector<char>* extra,
                                             std::string* error);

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

  // An agent to push weights to before it is heard from (the `agents` setting).
  void addKnownAgent(const std::string& id, double now);
  // Advances the clock that says which agents are live (arrivals advance it too).
  void tick(double now) { clock_ = std::max(clock_, now); }
  // Forgets the agents silent for agent_timeout seconds; returns their names.
  std::vector<std::string> forgetSilent(double now);

  // A weight push is due every push_every updates (and at once after a resume).
  bool pushDue() const;
  void markPushed() { pushedUpdates_ = learner_->updates(); }
  // The update count of the last markPushed() (-1 after a resume, before the first push): it
  // changes with every push, which is how the node's diagnostics see one.
  int64_t lastPushUpdates() const { return pushedUpdates_; }

  // Starts the checkpoint clock (seconds on any steady clock; the same clock as later `now`s).
  void startClock(double now) { checkpointTime_ = now; }
  // By count (checkpoint_every_updates) or by training time since the last one (seconds).
  bool checkpointDue(double now) const;
  // The checkpoint, `<path>.weights` and a `<path>.yaml` summary; `extra` is the caller's block.
  bool saveCheckpoint(const std::vector<char>& extra, double now, std::string* error);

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
  int64_t checkpointUpdates_ = 0;
  double checkpointTime_ = -1;  // when the last checkpoint (or the start) happened; -1: not yet
  bool resumed_ = false;
  int64_t resumedUpdates_ = 0, resumedReplay_ = 0;
};

}  // namespace train
}  // namespace e2dc
