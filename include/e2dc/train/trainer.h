// The single-process trainer: one task and the agent's step (agent_step.h, the one agent_node's
// AgentLoop takes too: uniform-random warm-up, then the actor's UCB or plain sampling) feeding a
// train::LearnerLoop (the learner, the replay buffer and the update-to-data schedule that
// learner_node runs too): the schedule's updates after each step, and a deterministic evaluation
// every eval_every steps. Saves and resumes checkpoints that continue bit for bit. Its wall time
// is booked by phase (step_breakdown.h) into Progress::breakdown.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/actor.h"
#include "e2dc/rl/config.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/sim/task.h"
#include "e2dc/train/agent_step.h"
#include "e2dc/train/learner_loop.h"
#include "e2dc/train/settings.h"
#include "e2dc/train/step_breakdown.h"

namespace e2dc {
namespace train {

// The trainer reads the settings of train::kTrainer (settings.h).
using TrainerConfig = Settings;

struct Evaluation {
  int64_t steps = 0;
  double mean = 0, stdDev = 0, minReturn = 0, maxReturn = 0;
  double meanLength = 0;
};

struct Progress {
  int64_t steps = 0, updates = 0, episodes = 0;
  // Rates since the run (or its resume) started, warm-up and evaluations included.
  double stepsPerSec = 0, updatesPerSec = 0;
  // Rates of the training since the previous report ended (its evaluation excluded): what the
  // run does now.
  double intervalStepsPerSec = 0, intervalUpdatesPerSec = 0;
  double lastEpisodeReturn = 0;
  int64_t diverged = 0;     // episodes the simulation ended by diverging
  std::string lastWarning;  // the task's message for the latest of them
  bool haveEval = false;
  Evaluation lastEval;
  rl::UpdateStats stats;
  // This process's wall time in run() and step() by phase, from its first call on (a resumed
  // run's counts from the resume: the breakdown is not in the checkpoint); set at each report and
  // at the end of run(). The phases add up to the time in those calls.
  StepBreakdown breakdown;
  // The part of `breakdown` since the previous report (the first: since the start), this
  // report's evaluation included.
  StepBreakdown intervalBreakdown;
};

class Trainer {
 public:
  // Returns null with *error for a bad configuration, task or checkpoint.
  static std::unique_ptr<Trainer> create(const TrainerConfig& config, std::string* error);

  // Runs until config.steps (or stopReturn); calls onProgress every logEvery steps and after each
  // evaluation. Returns false with *error if a step or checkpoint fails. A set *stop (a signal
  // handler's flag) ends the run after the step in progress, with its checkpoint written as at
  // the end of a run: stopped() is then true, and a resume continues bit for bit.
  bool run(const std::function<void(const Progress&)>& onProgress, std::string* error,
           const std::atomic<bool>* stop = nullptr);
  bool stopped() const { return stopped_; }

  // One environment step (plus its updates after warm-up), booked in the breakdown.
  bool step(std::string* error);
  // Deterministic policy for n episodes on a separate copy of the task (booked in the breakdown
  // when run() calls it). False with *error naming the episode and step when the task refuses a
  // step.
  bool evaluate(int episodes, Evaluation* out, std::string* error);

  bool saveCheckpoint(const std::string& path, std::string* error);

  const TrainerConfig& config() const { return config_; }
  const Progress& progress() const { return progress_; }
  const std::vector<Evaluation>& evaluations() const { return evals_; }
  rl::Learner<float>& learner() { return loop_->learner(); }
  rl::ReplayBuffer& replay() { return loop_->replay(); }
  LearnerLoop& loop() { return *loop_; }
  // What the next step acts on, and what the last one did: its action, the actor's decision
  // behind it (null for a warm-up action; an evaluate() since replaces it) and its transition.
  const std::vector<double>& observation() const { return obs_; }
  const std::vector<float>& lastAction() const { return actF_; }
  const rl::Decision* lastDecision() const { return step_->decision(); }
  const TransitionRecord& lastTransition() const { return transition_; }
  // The generator of the actions and the task's resets.
  Rng& rng() { return rng_; }

 private:
  Trainer() = default;
  std::vector<char> saveState() const;
  // step() after a lap of the clock: each phase of it ends with a lap.
  bool stepTimed(std::string* error);
  // Sets the progress's breakdowns to the clock's; `report` starts the next interval.
  void takeBreakdown(bool report);
  bool loadState(const std::vector<char>& bytes, std::string* error);
  void writeCsvRow(const Evaluation& e) const;

  TrainerConfig config_;
  std::unique_ptr<sim::Task> task_, evalTask_;
  std::unique_ptr<LearnerLoop> loop_;
  std::unique_ptr<AgentStep> step_;
  Rng rng_, evalRng_;
  const std::string agentName_ = "trainer";
  std::vector<double> obs_, nextObs_, actD_;
  std::vector<float> obsF_, nextObsF_, actF_;
  TransitionRecord transition_;
  double episodeReturn_ = 0;
  Progress progress_;
  std::vector<Evaluation> evals_;
  double startTime_ = 0;
  int64_t startSteps_ = 0, startUpdates_ = 0;
  double intervalStart_ = 0;  // when the previous report (and its evaluation) ended
  int64_t intervalSteps_ = 0, intervalUpdates_ = 0;
  bool stopped_ = false;
  PhaseClock clock_;
  StepBreakdown reported_;  // the breakdown at the previous report
};

}  // namespace train
}  // namespace e2dc
