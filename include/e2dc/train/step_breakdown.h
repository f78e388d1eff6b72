// Where e2dc_train's wall time goes, by phase of its step loop (trainer.h): the agent's decision,
// the task's step, storing the transition, the replay batches, the learner's updates, the actor's
// copy of the new weights, evaluations, progress lines and CSV rows, checkpoints and the loop's own
// bookkeeping. A PhaseClock books it by laps: each lap gives the time since the previous lap to
// one phase, so the phases add up to the wall time since the clock started, and a lap costs one
// clock read.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <string>

namespace e2dc {
namespace train {

// Seconds of wall time by phase, and the steps and updates taken in them.
struct StepBreakdown {
  int64_t steps = 0, updates = 0;
  double act = 0;          // the agent's decision: a warm-up draw or the actor's (UCB included)
  double env = 0;          // the task's steps and resets
  double store = 0;        // the transition made and added to the replay buffer
  double sample = 0;       // the batches gathered from the replay buffer for the updates
  double update = 0;       // the learner's updates on them
  double sync = 0;         // the actor's copy of the updated weights
  double eval = 0;         // evaluation episodes
  double log = 0;          // progress lines and CSV rows
  double checkpoint = 0;   // checkpoints written
  double other = 0;        // the loop's bookkeeping: rates, schedule and stop checks
  double seconds() const;  // all phases together
};

// A phase: its name and its field.
struct StepPhase {
  const char* name;
  double StepBreakdown::*seconds;
};
// Every phase, in the order of a step.
const std::array<StepPhase, 10>& stepPhases();

// What was counted after `earlier` (a copy of the same breakdown taken before).
StepBreakdown operator-(const StepBreakdown& later, const StepBreakdown& earlier);

// Each phase's share of the time and its ms per step, and the total:
// "act 1.2% 0.85 ms | env ... | other 0.0% 0.01 ms | 123.4 s over 1000 steps, 900 updates".
std::string describe(const StepBreakdown& b);

class PhaseClock {
 public:
  // The next lap counts from now (time before it is not booked).
  void start();
  // Books the time since the previous lap (or start) to `phase`.
  void lap(double StepBreakdown::*phase);
  // When the last lap (or start) was, in seconds of the steady clock.
  double lastLapSeconds() const;
  StepBreakdown& breakdown() { return b_; }
  const StepBreakdown& breakdown() const { return b_; }

 private:
  StepBreakdown b_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace train
}  // namespace e2dc
