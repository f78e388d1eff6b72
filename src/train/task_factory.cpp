#include "e2dc/train/task_factory.h"

#include "e2dc/sim/task_registry.h"

namespace e2dc {
namespace train {

std::unique_ptr<sim::Task> makeTask(const TaskSettings& task, std::string* error) {
  if (!sim::loadTaskLibraries(task.library, error)) return nullptr;
  return sim::makeTask(task.task, task.model, error);
}

void knownTaskSizes(const TaskSettings& task, int* obsDim, int* actDim) {
  int registryObs = 0, registryAct = 0;
  const bool inRegistry =
      task.model.empty() && sim::taskDims(task.task, &registryObs, &registryAct);
  *obsDim = task.obsDim > 0 || !inRegistry ? task.obsDim : registryObs;
  *actDim = task.actDim > 0 || !inRegistry ? task.actDim : registryAct;
}

bool resolveTaskSizes(const TaskSettings& task, int* obsDim, int* actDim, std::string* error) {
  if (*obsDim > 0 && *actDim > 0) return true;
  std::string why;
  auto built = makeTask(task, &why);
  if (!built) {
    if (error)
      *error = "task = '" + task.task + "': " + why +
               " (set obs_dim and act_dim for a simulator outside the core)";
    return false;
  }
  *obsDim = built->spec().obsDim;
  *actDim = built->spec().actDim;
  return true;
}

}  // namespace train
}  // namespace e2dc
