// The single-process trainer: one task, the actor (UCB or plain sampling), the learner and the
// replay buffer in one loop, on the reference's schedule: uniform-random warm-up steps, then
// `updatesPerStep` gradient steps per environment step, and a deterministic evaluation every
// `evalEvery` steps. Saves and resumes checkpoints that continue bit for bit.
#pragma once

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

namespace e2dc {
namespace train {

struct TrainerConfig {
  std::string task = "cartpole";
  std::string model;            // MJCF override; empty: the task's own
  int64_t steps = 100000;       // environment steps in total
  int64_t warmupSteps = 10000;  // uniform-random actions before the first update
  int updatesPerStep = 1;       // gradient steps per environment step after warm-up
  int64_t evalEvery = 5000;     // 0: never
  int evalEpisodes = 10;
  int64_t replayCapacity = 1000000;
  int64_t logEvery = 1000;      // progress line period in steps; 0: quiet
  std::string csvPath;          // evaluations as CSV; empty: none
  std::string checkpointPath;   // empty: none
  int64_t checkpointEvery = 0;  // steps; 0: only at the end (when a path is set)
  bool resume = false;          // start from checkpointPath
  double stopReturn = std::numeric_limits<double>::quiet_NaN();  // stop once an eval reaches it
  rl::LearnerConfig learner;
  rl::ActorConfig actor;
};

// Sets a trainer key (task, model, steps, warmup_steps, updates_per_step, eval_every,
// eval_episodes, replay_capacity, log_every, csv, checkpoint, checkpoint_every, resume,
// stop_return) or any learner/actor key of rl::setOption.
bool setTrainerOption(const std::string& key, const std::string& value, TrainerConfig* config,
                      std::string* error);
// Applies a flat YAML file's keys in order ("variant" first, so the others override it).
bool loadTrainerConfigFile(const std::string& path, TrainerConfig* config, std::string* error);

struct Evaluation {
  int64_t steps = 0;
  double mean = 0, stdDev = 0, minReturn = 0, maxReturn = 0;
  double meanLength = 0;
};

struct Progress {
  int64_t steps = 0, updates = 0, episodes = 0;
  double stepsPerSec = 0, updatesPerSec = 0;
  double lastEpisodeReturn = 0;
  int64_t diverged = 0;     // episodes the simulation ended by diverging
  std::string lastWarning;  // the task's message for the latest of them
  bool haveEval = false;
  Evaluation lastEval;
  rl::UpdateStats stats;
};

class Trainer {
 public:
  // Returns null with *error for a bad configuration, task or checkpoint.
  static std::unique_ptr<Trainer> create(const TrainerConfig& config, std::string* error);

  // Runs until config.steps (or stopReturn); calls onProgress every logEvery steps and after each
  // evaluation. Returns false with *error if a step or checkpoint fails.
  bool run(const std::function<void(const Progress&)>& onProgress, std::string* error);

  // One environment step (plus its updates after warm-up).
  bool step(std::string* error);
  // Deterministic policy for n episodes on a separate copy of the task.
  Evaluation evaluate(int episodes);

  bool saveCheckpoint(const std::string& path, std::string* error) const;

  const TrainerConfig& config() const { return config_; }
  const Progress& progress() const { return progress_; }
  const std::vector<Evaluation>& evaluations() const { return evals_; }
  rl::Learner<float>& learner() { return *learner_; }
  rl::ReplayBuffer& replay() { return *replay_; }

 private:
  Trainer() = default;
  std::vector<char> saveState() const;
  bool loadState(const std::vector<char>& bytes, std::string* error);
  void writeCsvRow(const Evaluation& e) const;

  TrainerConfig config_;
  std::unique_ptr<sim::Task> task_, evalTask_;
  std::unique_ptr<rl::Learner<float>> learner_;
  std::unique_ptr<rl::Actor> actor_;
  std::unique_ptr<rl::ReplayBuffer> replay_;
  Rng rng_, evalRng_;
  rl::Batch<float> batch_;
  std::vector<double> obs_, nextObs_, actD_;
  std::vector<float> obsF_, nextObsF_, actF_;
  double episodeReturn_ = 0;
  Progress progress_;
  std::vector<Evaluation> evals_;
  double startTime_ = 0;
  int64_t startSteps_ = 0, startUpdates_ = 0;
};

}  // namespace train
}  // namespace e2dc
