// The open registry of tasks by name. A task registers itself with a static TaskRegistrar in its
// own source file: the core's tasks do so in src/sim/core_tasks.cpp, and a task of another package
// does the same in a shared library that the programs load with the `task_library` setting
// (loadTaskLibraries). docs/simulators.md walks through both.
//
//   namespace {
//   const e2dc::sim::TaskRegistrar kReacher(
//       {"reacher2d", 6, 2, "", "a planar reacher"},
//       [](const std::string& /*modelPath*/, std::string* error) -> std::unique_ptr<Task> {
//         return std::make_unique<Reacher2d>();
//       });
//   }
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/task.h"

namespace e2dc {
namespace sim {

// What the registry knows of a task without making it.
struct TaskInfo {
  std::string name;  // what `task` / --task names: letters, digits, '_' and '-'
  int obsDim = 0;    // observation and action sizes with the task's own model (makeTask checks
  int actDim = 0;    // the task it made against them)
  // The model file the task reads when none is given: a path relative to modelDirectory() or an
  // absolute one. Empty for a task that reads no file (then a `model` override is refused).
  std::string modelFile;
  std::string summary;  // one line, for e2dc_task_info --list
};

// Makes the task. modelPath is the file to read (the task's own, or the user's `model` override),
// empty for a task without a model file. Returns null and fills *error when it cannot.
using TaskFactory =
    std::function<std::unique_ptr<Task>(const std::string& modelPath, std::string* error)>;

// Adds a task. Refused (false, *error naming the task and the reason) when the name is empty or
// has other characters than letters, digits, '_' and '-', is taken already (saying by whom), when
// obsDim or actDim is not positive, or when make is empty.
bool registerTask(TaskInfo info, TaskFactory make, std::string* error);

// registerTask at static initialisation: the core's tasks and a library's are registered by one of
// these at namespace scope. A refusal is kept and reported by loadTaskLibraries (for a library's
// task) or by the next makeTask/registeredTasks call (a core task's: a programming error).
class TaskRegistrar {
 public:
  TaskRegistrar(TaskInfo info, TaskFactory make);
};

// Loads shared libraries that register tasks, given as a ':'-separated list (empty: none) of paths
// or of bare file names, which are found as dlopen finds them (LD_LIBRARY_PATH: a sourced catkin
// workspace's lib/ folders, then the system's). A library already loaded is not loaded again.
// Fails, naming the library, when it cannot be loaded (dlopen's message), registers no task, or
// one of its registrations was refused.
bool loadTaskLibraries(const std::string& paths, std::string* error);

// Every registered task, the core's first, then each library's in the order they were loaded.
std::vector<TaskInfo> registeredTasks();

// The names makeTask knows, in the order of registeredTasks().
std::vector<std::string> taskNames();

// The registered task called name; false for an unknown name.
bool findTask(const std::string& name, TaskInfo* info);

// Where the task called name was registered: "built in" (linked into the program: the core's
// tasks), the path of the library that registered it, or "" for an unknown name.
std::string taskOrigin(const std::string& name);

// Creates a task by name. modelPath overrides the task's own model file with another one that has
// the same joints and actuators; empty uses the task's (TaskInfo::modelFile). Returns null and
// fills *error when the name is unknown (listing the known ones), the task takes no model file but
// one was given, the factory fails, or the task it made does not keep the registry's promises: its
// spec's name, obsDim and actDim as registered, dt > 0, maxSteps > 0, at most kMaxRewardTerms
// reward terms.
std::unique_ptr<Task> makeTask(const std::string& name, const std::string& modelPath,
                               std::string* error);

// The model file a task reads when no model is given (empty for an unknown name or a task that
// reads none).
std::string defaultModelPath(const std::string& name);

// Observation and action sizes of a registered task with its own model, without making it. False
// for an unknown name.
bool taskDims(const std::string& name, int* obsDim, int* actDim);

// The directory the core's MJCF models are read from: $E2DC_MODEL_DIR if set; else
// share/e2dc/models beside the lib/ folder the core was loaded from (found at run time: the install
// space's models, or the devel space's link to the source tree's); else the source tree's models/
// (a build without catkin).
std::string modelDirectory();

}  // namespace sim
}  // namespace e2dc
