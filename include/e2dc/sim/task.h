// The task interface: what the trainer, the simulator node and the tools need from a simulated
// environment, whatever engine steps it. Observations and actions are plain double arrays of the
// sizes in TaskSpec; actions are in [-1, 1] and each task scales them to its actuators. Tasks are
// made by name through the registry (sim/task_registry.h); docs/simulators.md shows how to add one.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "e2dc/sim/scene.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace sim {

// The most reward terms a task may report (StepResult::terms is a fixed array, so a step
// allocates nothing).
constexpr int kMaxRewardTerms = 8;

// What every task has, whatever its engine. Engine-specific facts (a MuJoCo task's nq, nv, nu,
// timestep and frame skip) belong to the task's own class and reach tools through details().
struct TaskSpec {
  std::string name;     // registry name, e.g. "cartpole", "halfcheetah"
  int obsDim = 0;       // observation length
  int actDim = 0;       // action length
  double dt = 0;        // control period: simulated seconds per step (> 0)
  int maxSteps = 1000;  // time limit in steps: reaching it is a truncation, not a termination
  // The names of the reward's terms, in the order of StepResult::terms (at most kMaxRewardTerms),
  // chosen by the task: e.g. forward, control, healthy, contact for the MuJoCo locomotion tasks.
  std::vector<std::string> rewardTerms;
};

struct StepResult {
  double reward = 0;  // the sum of the terms
  // The reward split into the task's terms: terms[i] is spec().rewardTerms[i]; the rest are 0.
  std::array<double, kMaxRewardTerms> terms{};
  bool terminated = false;  // a true termination (unhealthy, fallen, diverged): no bootstrap
  bool truncated = false;   // the time limit cut the episode: still bootstraps
  bool diverged = false;    // the simulation went non-finite or the engine warned; also terminated
  std::string warning;      // why it diverged, when it did
};

class Task {
 public:
  virtual ~Task() = default;

  virtual const TaskSpec& spec() const = 0;

  // Starts an episode: resets the simulation with the task's reset noise drawn from rng and
  // writes the first observation into obs (spec().obsDim values).
  virtual void reset(Rng& rng, double* obs) = 0;

  // Applies one action (actDim values in [-1, 1]; values outside are clipped) for one control
  // period and writes the next observation into obs. Returns false and fills *error, without
  // touching the simulation, when the action has the wrong size or a non-finite value
  // (checkAction below). Sets truncated when the step reaches spec().maxSteps without terminating.
  virtual bool step(const double* action, int actDim, double* obs, StepResult* result,
                    std::string* error) = 0;

  // Writes the observation of the current state (obsDim values).
  virtual void observe(double* obs) const = 0;

  // Steps taken in the current episode.
  virtual int episodeStep() const = 0;

  // The root body's pose in the world (position xyz, quaternion wxyz), for tf. A task without a
  // body to show reports the origin and the identity.
  virtual void rootPose(double pos[3], double quat[4]) const {
    pos[0] = pos[1] = pos[2] = 0.0;
    quat[0] = 1.0;
    quat[1] = quat[2] = quat[3] = 0.0;
  }

  // What the task looks like (sim/scene.h): its bodies and their visual shapes. A task with
  // nothing to show leaves the layout empty.
  virtual void sceneLayout(SceneLayout* layout) const {
    layout->bodies.clear();
    layout->shapes.clear();
  }

  // Changes whenever sceneLayout would describe something else (new terrain); 0 for a layout
  // fixed for the task's lifetime.
  virtual uint64_t sceneVersion() const { return 0; }

  // The world pose of every body of the layout, in its order (resizes poses to match).
  virtual void bodyPoses(std::vector<Pose>* poses) const { poses->clear(); }

  // Segments worth drawing that are not bodies, e.g. lidar rays (empty by default).
  virtual void sceneRays(std::vector<SceneRay>* rays) const { rays->clear(); }

  // The full simulation state (engine state, episode step, anything the next step reads) as a
  // flat vector, so that a checkpoint resumes an episode bit for bit. setState refuses a vector of
  // the wrong size or with a non-finite value, naming the task, and then changes nothing.
  virtual std::vector<double> getState() const = 0;
  virtual bool setState(const std::vector<double>& state, std::string* error) = 0;

  // Engine-specific facts as (key, value) lines for e2dc_task_info, e.g. ("engine", "mujoco"),
  // ("nq", "6"). Empty by default.
  virtual std::vector<std::pair<std::string, std::string>> details() const { return {}; }
};

// The check every task makes before it steps: actDim is spec.actDim and every value is finite.
// Returns false and fills *error ("action has 3 values, task 'hopper' takes 2", "action[1] is nan
// (not finite)") otherwise.
bool checkAction(const TaskSpec& spec, const double* action, int actDim, std::string* error);

// The index of the reward term called name in spec.rewardTerms, or -1.
int rewardTermIndex(const TaskSpec& spec, const std::string& name);

}  // namespace sim
}  // namespace e2dc
