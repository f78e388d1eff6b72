// Distribution matching (the paper's Table 2 and Figure 2): from one fixed start state (the task's
// reset with a given seed) and one fixed first action, R Monte-Carlo rollouts of the stochastic
// policy to the episode's end give an empirical distribution of discounted returns; the critic's
// quantiles of min(Z1, Z2) at that state-action give its predicted one. The two are compared by
// their 1-Wasserstein distance, means and standard deviations.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/rl/learner.h"
#include "e2dc/train/trainer.h"

namespace e2dc {
namespace train {

struct DistMatchOptions {
  uint64_t startSeed = 0;          // the start state is task.reset(Rng(startSeed))
  bool sampleFirstAction = false;  // false: tanh(mu) at the start state; true: one policy sample
  int rollouts = 500;              // R
  int criticQuantiles = 0;         // fractions (i + 0.5)/n of the critic; 0: num_quantiles
  uint64_t seed = 0;               // rollout r samples from Rng(rolloutSeed(seed, r))
  int threads = 0;                 // rollout threads; 0: all cores. Results do not depend on it
  // Adds the entropy terms the critic's soft targets contain:
  // -alpha * gamma^t * log pi(a_t|s_t) for t >= 1 (the first action is given, so not t = 0).
  bool soft = false;
};

struct DistMatchResult {
  std::vector<double> startObs;     // obsDim
  std::vector<double> firstAction;  // actDim, in [-1, 1]
  double gamma = 0, alpha = 0;
  std::vector<double> returns;    // R discounted returns, in rollout order
  std::vector<int> lengths;       // R episode lengths (steps)
  int64_t terminated = 0;         // rollouts that ended by a termination (not the time limit)
  int64_t diverged = 0;           // of those, rollouts whose simulation diverged
  int threads = 0;                // rollout threads used
  std::vector<double> fractions;  // n midpoints (i + 0.5)/n
  std::vector<double> quantiles;  // n values of min(Z1, Z2) there, sorted
  // The comparison (population standard deviations).
  double w1 = 0, rolloutMean = 0, rolloutStd = 0, criticMean = 0, criticStd = 0;
};

// The seed of rollout r's generator: a mix of (seed, r), so each rollout's draws are its own.
uint64_t rolloutSeed(uint64_t seed, int64_t r);

// Fills w1 and the means and stds of *result from its returns and quantiles.
void summarizeMatch(DistMatchResult* result);

// Loads an e2dc_train checkpoint into a trainer built from config (which must name the task,
// variant and sizes the checkpoint was trained with; its csv path is ignored, nothing is written).
// Returns null with *error naming the mismatch otherwise.
std::unique_ptr<Trainer> loadTrainedCheckpoint(TrainerConfig config, const std::string& path,
                                               std::string* error);

// Runs the rollouts and evaluates the critic for the learner trained on config's task. progress
// (optional) is called with (done, total) after each rollout that completes another tenth, from
// one thread at a time. Returns false with *error for a scalar critic, bad options or a task that
// cannot be made.
bool matchDistribution(const TrainerConfig& config, const rl::Learner<float>& learner,
                       const DistMatchOptions& options,
                       const std::function<void(int, int)>& progress, DistMatchResult* result,
                       std::string* error);

// Writes the CSV "kind,index,fraction,value,length": one "rollout" row per return (fraction
// empty) and one "critic" row per quantile (length empty), after '#' lines with the summary.
bool writeMatchCsv(const std::string& path, const DistMatchResult& result,
                   const std::string& description, std::string* error);

}  // namespace train
}  // namespace e2dc
