// The health of the e2dc nodes as their /diagnostics report it, without ROS: plain numbers in, a
// level (OK / WARN / ERROR, with diagnostic_msgs' values), a one-line message and key/value pairs
// out. The thresholds are settings (HealthSettings: the diag_* keys). The trackers turn what a
// node sees over time (updates, decisions, steps, each with the time it happened) into those
// numbers, so every threshold is tested as time passes without a clock or ROS.
//
//   learner  ERROR  no update for diag_stall_error s while updates are due
//            WARN   ... for diag_stall_warn s; update-to-data more than diag_utd_tolerance below
//                   its target and more updates behind than the throttle allows
//                   (target * (utd_slack * agents + 1) + 1); a refused transition in the last
//                   period
//   agent    WARN   the throttle has held its action for diag_held_warn s; in train mode after
//                   warm-up, its weights unchanged for diag_policy_age_warn s; no observation
//                   for diag_observation_warn s (since the agent started when it has had none:
//                   a restarted agent whose simulator is gone says so too)
//   sim      WARN   a divergence in the last period
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "e2dc/train/learner_loop.h"
#include "e2dc/train/settings.h"

namespace e2dc {
namespace train {

enum class HealthLevel : uint8_t { kOk = 0, kWarn = 1, kError = 2 };  // DiagnosticStatus levels
const char* healthLevelName(HealthLevel l);                           // OK | WARN | ERROR

struct Health {
  HealthLevel level = HealthLevel::kOk;
  std::string message;
  std::vector<std::pair<std::string, std::string>> values;  // in a fixed, documented order
  // Raises the level to `l` (never lowers it) and appends `why` to the message.
  void raise(HealthLevel l, const std::string& why);
  // The value of `key` ("" when absent).
  std::string value(const std::string& key) const;
};

// ---- the learner

struct LearnerHealthInput {
  LoopStats stats;
  int agents = 0;              // agents the learner knows
  int64_t utdSlack = 0;        // transitions each agent may run ahead of the ratio (utd_slack)
  bool checkpointing = false;  // a checkpoint path is set
  double period = 0;           // s that the rates and the "last period" counts cover
  double updateRate = 0, transitionRate = 0;  // per s over the period
  int64_t refusedInPeriod = 0;
  bool updateDue = false;
  double stalledFor = 0;        // s updates have been due with none done (0 when none is due)
  double sinceUpdate = -1;      // s since the last update; negative: none yet
  double sincePush = -1;        // s since the last weight push; negative: none yet
  double sinceCheckpoint = -1;  // s since this run last wrote the checkpoint; negative: not yet
};
Health learnerHealth(const LearnerHealthInput& in, const HealthSettings& t);

// Follows the learner's loop on every pass and makes one LearnerHealthInput per report. Not
// thread-safe: the learner node reports from another thread and locks around both calls.
class LearnerHealthTracker {
 public:
  // On every pass of the training loop (cheap, allocates nothing). `pushMarker` changes when
  // weights are pushed (LearnerLoop::lastPushUpdates()).
  void observe(const LoopStats& s, bool updateDue, int64_t pushMarker, int agents, int64_t utdSlack,
               bool checkpointing, double now);
  // The input for a report at `now` (a training loop that stopped observing is stalled by then
  // if an update was due); starts the next period.
  LearnerHealthInput report(double now);

 private:
  bool observed_ = false;
  LoopStats stats_;
  bool due_ = false, checkpointing_ = false;
  int agents_ = 0;
  int64_t utdSlack_ = 0, pushMarker_ = 0;
  double start_ = 0, dueSince_ = -1, lastUpdate_ = -1, lastPush_ = -1, lastCheckpoint_ = -1;
  double reportTime_ = -1;
  int64_t reportUpdates_ = 0, reportTransitions_ = 0, reportRefused_ = 0;
};

// ---- the agent

// What the agent is at the moment of a report.
struct AgentState {
  bool eval = false, throttled = false, warmup = false;
  std::string rule;  // how the next decision chooses: ucb | mean | cvar | sample | deterministic
  int64_t decisions = 0, published = 0;
  uint64_t policyVersion = 0;
};

struct AgentHealthInput {
  AgentState state;
  double period = 0, decisionRate = 0;       // decisions per s over the period
  double latencyMean = -1, latencyMax = -1;  // s per decision over the period; negative: none
  double policyAge = 0;                      // s since the weights last changed (or the start)
  bool held = false;                         // an observation waits and the throttle holds it
  double heldFor = 0;                        // s the current hold has lasted
  double sinceObservation = 0;               // s since the last observation (or the start)
};
Health agentHealth(const AgentHealthInput& in, const HealthSettings& t);

class AgentHealthTracker {
 public:
  void start(uint64_t policyVersion, double now);
  // After every try to act: `acted` (a decision, which took `seconds` of wall time) and whether
  // an observation still waits for its action (then the throttle holds it).
  void onTry(bool acted, double seconds, bool pending, double now);
  // The weights' version now (their age restarts when it changes).
  void noteVersion(uint64_t version, double now);
  // An observation arrived (refused or not: the simulator is there).
  void onObservation(double now) { lastObservation_ = now; }
  AgentHealthInput report(const AgentState& state, double now);

 private:
  double start_ = 0, reportTime_ = -1, versionTime_ = 0, heldSince_ = -1, lastObservation_ = -1;
  uint64_t version_ = 0;
  int64_t decisions_ = 0;  // in this period
  double latencySum_ = 0, latencyMax_ = 0;
};

// ---- the simulator

struct SimHealthInput {
  bool lockstep = true;
  int64_t steps = 0, episodes = 0, divergences = 0, divergencesInPeriod = 0;
  double period = 0, stepRate = 0;  // steps per s over the period
  double sinceStep = -1;            // s since the last step; negative: none yet
  std::string lastDivergence;       // the last divergence's warning ("" if none)
};
Health simHealth(const SimHealthInput& in);

class SimHealthTracker {
 public:
  void start(double now) { start_ = now; }
  // After every step; `warning` is read only when it diverged.
  void onStep(bool diverged, const std::string& warning, bool episodeEnded, double now);
  SimHealthInput report(bool lockstep, double now);

 private:
  double start_ = 0, reportTime_ = -1, lastStep_ = -1;
  int64_t steps_ = 0, episodes_ = 0, divergences_ = 0;
  int64_t reportSteps_ = 0, reportDivergences_ = 0;
  std::string lastDivergence_;
};

}  // namespace train
}  // namespace e2dc
