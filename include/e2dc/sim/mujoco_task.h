// Shared machinery of every MuJoCo task: owns the model and data, checks actions, scales them to
// the actuator range, steps frameSkip times, fills cfrc_ext, detects divergence, and applies the
// time limit. A concrete task supplies its observation, reward, termination and reset noise.
#pragma once

#include <mujoco/mujoco.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/task.h"
#include "e2dc/sim/task_registry.h"

namespace e2dc {
namespace sim {

// A MuJoCo task's spec: the engine-neutral part, plus the model's sizes, which the model must
// have, and the stepping. actDim is nu, and dt is timestep * frameSkip (both set from the model).
struct MujocoSpec : TaskSpec {
  int nq = 0;           // MuJoCo position coordinates
  int nv = 0;           // MuJoCo velocity coordinates
  int nu = 0;           // actuators
  double timestep = 0;  // MuJoCo timestep (s), the model's
  int frameSkip = 1;    // mj_step calls per env step
};

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// Loads an MJCF file; returns null and fills *error on failure.
MjModelPtr loadModel(const std::string& path, std::string* error);

class MujocoTask;

// A registry factory for a MuJoCo task: loads the MJCF at the path the registry gives, then
// create(model, error) builds the task on it.
TaskFactory mujocoFactory(
    std::function<std::unique_ptr<Task>(MjModelPtr model, std::string* error)> create);

// For a task's create(): the task when its model fits (see MujocoTask::fits), else null with
// *error. constructionError is what the constructor reported; taken by reference, so it is read
// here, after the constructor ran, whatever the order the caller's arguments were evaluated in.
template <class T>
std::unique_ptr<T> acceptTask(std::unique_ptr<T> task, const std::string& constructionError,
                              int rootJointType, int nbody, std::string* error) {
  std::string why = constructionError;
  if (task->fits(rootJointType, nbody, &why)) return task;
  if (error) *error = why;
  return nullptr;
}

class MujocoTask : public Task {
 public:
  const TaskSpec& spec() const override { return spec_; }
  const MujocoSpec& mujocoSpec() const { return spec_; }
  // engine mujoco, nq, nv, nu, timestep, frame_skip.
  std::vector<std::pair<std::string, std::string>> details() const override;
  void reset(Rng& rng, double* obs) override;
  bool step(const double* action, int actDim, double* obs, StepResult* result,
            std::string* error) override;
  int episodeStep() const override { return episodeStep_; }
  void rootPose(double pos[3], double quat[4]) const override;
  // Bodies 1 .. nbody - 1 by their model names ("body<i>" when unnamed), in model order; a shape
  // per visual geom (groups 0-2, as MuJoCo's viewer shows by default, and not fully transparent)
  // in the colour MuJoCo draws it with; geoms of the world body are fixed in the world.
  void sceneLayout(SceneLayout* layout) const override;
  void bodyPoses(std::vector<Pose>* poses) const override;  // xpos, xquat
  std::vector<double> getState() const override;
  bool setState(const std::vector<double>& state, std::string* error) override;

  // Whether the model was taken (dimensions fit) and its first joint has rootJointType (mjJNT_FREE,
  // mjJNT_SLIDE, ...; -1: any) and, when nbody > 0, it has nbody bodies. Otherwise false and *error
  // names the task and the mismatch (keeping the constructor's message when that one failed).
  bool fits(int rootJointType, int nbody, std::string* error) const;

  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }

  void observe(double* obs) const override = 0;

 protected:
  // Takes the model; checks nq/nv/nu against spec (fills *error and leaves ok() false if they
  // differ) and derives actDim, timestep and dt from the model.
  MujocoTask(MujocoSpec spec, MjModelPtr model, std::string* error);

  bool ok() const { return ok_; }

  // Adds the task's reset noise to qpos/qvel of freshly reset data (before mj_forward).
  virtual void applyResetNoise(Rng& rng) = 0;

  // Called before the frameSkip steps (e.g. to record the position the forward reward needs).
  virtual void beforeStep() {}

  // A value beforeStep() reads from data that MuJoCo leaves from inside the last step (xpos,
  // xipos), which setState's mj_forward would recompute differently; saved with the state so a
  // resumed step reads what an uninterrupted one would.
  virtual double stepAnchor() const { return 0.0; }
  virtual void restoreStepAnchor(double /*value*/) {}

  // Fills the reward terms (in the order of spec().rewardTerms) and terminated after the steps;
  // ctrl holds the scaled action. The reward is the terms' sum.
  virtual void evaluate(const double* ctrl, StepResult* result) = 0;

  // Index of the body whose pose rootPose reports (default: body 1, the first non-world body).
  int rootBody_ = 1;

 private:
  MujocoSpec spec_;
  MjModelPtr model_;
  MjDataPtr data_;
  bool ok_ = false;
  int episodeStep_ = 0;
  std::vector<double> ctrl_;
};

}  // namespace sim
}  // namespace e2dc
