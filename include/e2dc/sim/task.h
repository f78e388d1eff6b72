// The task interface: what the trainer, the simulator node and the tools need from a simulated
// environment. Observations and actions are plain double arrays of the sizes in TaskSpec; actions
// are in [-1, 1] and each task scales them to its actuator range.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "e2dc/util/rng.h"

namespace e2dc {
namespace sim {

struct TaskSpec {
  std::string name;     // registry name, e.g. "cartpole", "halfcheetah"
  int nq = 0;           // MuJoCo position coordinates
  int nv = 0;           // MuJoCo velocity coordinates
  int nu = 0;           // actuators
  int obsDim = 0;       // observation length
  int actDim = 0;       // action length (== nu)
  double timestep = 0;  // MuJoCo timestep (s)
  int frameSkip = 1;    // mj_step calls per env step
  double dt = 0;        // timestep * frameSkip (s)
  int maxSteps = 1000;  // time limit: a truncation, not a termination
};

// The reward split into the terms users want to see; `reward` in StepResult is their sum.
struct RewardTerms {
  double forward = 0;  // forward-progress term (or the standup term)
  double control = 0;  // minus the control cost (<= 0)
  double healthy = 0;  // healthy / alive bonus
  double contact = 0;  // minus the contact cost (<= 0)
};

struct StepResult {
  double reward = 0;
  RewardTerms terms;
  bool terminated = false;  // a true termination (unhealthy, fallen, diverged): no bootstrap
  bool truncated = false;   // the time limit cut the episode: still bootstraps
  bool diverged = false;    // the simulation went non-finite or MuJoCo warned; also terminated
  std::string warning;      // why it diverged, when it did
};

class Task {
 public:
  virtual ~Task() = default;

  virtual const TaskSpec& spec() const = 0;

  // Starts an episode: resets the simulation with the task's reset noise drawn from rng and
  // writes the first observation into obs (spec().obsDim values).
  virtual void reset(Rng& rng, double* obs) = 0;

  // Applies one action (actDim values in [-1, 1]; values outside are clipped) for frameSkip
  // MuJoCo steps and writes the next observation into obs. Returns false and fills *error, without
  // touching the simulation, when the action has the wrong size or a non-finite value.
  virtual bool step(const double* action, int actDim, double* obs, StepResult* result,
                    std::string* error) = 0;

  // Writes the observation of the current state (obsDim values).
  virtual void observe(double* obs) const = 0;

  // Steps taken in the current episode.
  virtual int episodeStep() const = 0;

  // The root body's pose in the world (position xyz, quaternion wxyz), for tf.
  virtual void rootPose(double pos[3], double quat[4]) const = 0;

  // The full simulation state (time, qpos, qvel, act, warm start, episode step) as a flat vector,
  // so a checkpoint can resume an episode bit for bit. setState refuses a vector of the wrong size.
  virtual std::vector<double> getState() const = 0;
  virtual bool setState(const std::vector<double>& state, std::string* error) = 0;
};

// Creates a task by name (see taskNames()). modelPath overrides the task's own MJCF file with
// another one that has the same joints and actuators; empty uses models/<name>.xml. Returns null
// and fills *error when the name is unknown or the model cannot be loaded or does not fit, or
// when a modelPath is given to a task that reads no model file (the Box2D tasks).
std::unique_ptr<Task> makeTask(const std::string& name, const std::string& modelPath,
                               std::string* error);

// The MJCF file a task uses when no model is given (empty for an unknown name or a task that
// reads no model file).
std::string defaultModelPath(const std::string& name);

// Observation and action sizes of a known task with its own model, without loading it. False
// for an unknown name.
bool taskDims(const std::string& name, int* obsDim, int* actDim);

// The names makeTask knows, in a stable order.
std::vector<std::string> taskNames();

// The directory the MJCF models are read from: $E2DC_MODEL_DIR if set; else share/e2dc/models
// beside the lib/ folder the core was loaded from (found at run time: the install space's models,
// or the devel space's link to the source tree's); else the source tree's models/ (a build
// without catkin).
std::string modelDirectory();

}  // namespace sim
}  // namespace e2dc
