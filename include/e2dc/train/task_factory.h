// The task a program's settings name (the `task`, `model`, `task_library`, `obs_dim` and `act_dim`
// keys of train/settings.h): built, or only its observation and action sizes learnt.
#pragma once

#include <memory>
#include <string>

#include "e2dc/sim/task.h"

namespace e2dc {
namespace train {

struct TaskSettings {
  std::string task = "cartpole";  // a registered task (sim::taskNames())
  std::string model;              // MJCF override; empty: the task's own
  std::string library;            // ':'-separated shared libraries that register more tasks
  int obsDim = 0, actDim = 0;     // 0: the task's; both set: a simulator outside the core
};

// Loads task.library (sim::loadTaskLibraries), then sim::makeTask(task.task, task.model). Null with
// *error saying which step failed.
std::unique_ptr<sim::Task> makeTask(const TaskSettings& task, std::string* error);

// The sizes known without building the task: obs_dim/act_dim where set, else the registry's for a
// task with its own model; 0 where neither says (a `model` file, a library's task not loaded yet).
void knownTaskSizes(const TaskSettings& task, int* obsDim, int* actDim);

// *obsDim and *actDim where both are above 0 already (as knownTaskSizes leaves them), else those of
// the task built with its model. False with *error naming the task and why, and how to give the
// sizes of a simulator outside the core (obs_dim, act_dim).
bool resolveTaskSizes(const TaskSettings& task, int* obsDim, int* actDim, std::string* error);

}  // namespace train
}  // namespace e2dc
