// The registry of tasks by name. A MuJoCo entry loads its MJCF (the task's own, or a user's) and
// builds the task's logic on it; an entry of another engine builds its task without a model file.
#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>

#include "e2dc/sim/ant_task.h"
#include "e2dc/sim/bipedal_walker_task.h"
#include "e2dc/sim/cartpole_task.h"
#include "e2dc/sim/halfcheetah_task.h"
#include "e2dc/sim/hopper_task.h"
#include "e2dc/sim/humanoid_standup_task.h"
#include "e2dc/sim/humanoid_task.h"
#include "e2dc/sim/swimmer_task.h"
#include "e2dc/sim/walker2d_task.h"

namespace e2dc {
namespace sim {

namespace {

using Factory = std::function<std::unique_ptr<Task>(MjModelPtr, std::string*)>;
// A task that reads no model file (another engine's).
using ModelFreeFactory = std::function<std::unique_ptr<Task>()>;

struct Entry {
  const char* name;
  const char* modelFile;  // null for a task without a model file (then makeFree builds it)
  int obsDim, actDim;     // of the task's own model (task_registry_test checks them against it)
  Factory make;
  ModelFreeFactory makeFree = nullptr;
};

template <class T>
Factory factory() {
  return [](MjModelPtr model, std::string* error) -> std::unique_ptr<Task> {
    return T::create(std::move(model), error);
  };
}

Factory antFactory(bool contactForces) {
  return [contactForces](MjModelPtr model, std::string* error) -> std::unique_ptr<Task> {
    return AntTask::create(std::move(model), contactForces, error);
  };
}

ModelFreeFactory bipedalFactory(bool hardcore) {
  return [hardcore]() -> std::unique_ptr<Task> {
    return std::make_unique<BipedalWalkerTask>(hardcore);
  };
}

const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = {
      {"cartpole", "cartpole.xml", 4, 1, factory<CartPoleTask>()},
      {"halfcheetah", "halfcheetah.xml", 17, 6, factory<HalfCheetahTask>()},
      {"hopper", "hopper.xml", 11, 3, factory<HopperTask>()},
      {"walker2d", "walker2d.xml", 17, 6, factory<Walker2dTask>()},
      {"ant", "ant.xml", 27, 8, antFactory(false)},
      // The ant with the 111-value observation (clipped contact forces) and the contact cost.
      {"ant_contact", "ant.xml", 111, 8, antFactory(true)},
      {"humanoid", "humanoid.xml", 376, 17, factory<HumanoidTask>()},
      {"humanoidstandup", "humanoidstandup.xml", 376, 17, factory<HumanoidStandupTask>()},
      {"swimmer", "swimmer.xml", 8, 2, factory<SwimmerTask>()},
      // Box2D (Gymnasium's BipedalWalker-v3 and its hardcore terrain).
      {"bipedal_walker", nullptr, 24, 4, nullptr, bipedalFactory(false)},
      {"bipedal_walker_hardcore", nullptr, 24, 4, nullptr, bipedalFactory(true)},
  };
  return entries;
}

}  // namespace

bool taskDims(const std::string& name, int* obsDim, int* actDim) {
  for (const auto& e : registry()) {
    if (name != e.name) continue;
    *obsDim = e.obsDim;
    *actDim = e.actDim;
    return true;
  }
  return false;
}

std::string modelDirectory() {
  const char* env = std::getenv("E2DC_MODEL_DIR");
  if (env && *env) return env;
  // <prefix>/share/e2dc/models beside the <prefix>/lib this code was loaded from: the install
  // space's copy, or the devel space's link to the source tree's. Found once, at run time.
  static const std::string beside = []() -> std::string {
    namespace fs = std::filesystem;
    Dl_info info;
    if (!dladdr(reinterpret_cast<void*>(&modelDirectory), &info) || !info.dli_fname) return "";
    std::error_code ec;
    const fs::path lib = fs::absolute(info.dli_fname, ec);
    if (ec) return "";
    const fs::path dir = (lib.parent_path() / "../share/e2dc/models").lexically_normal();
    return fs::is_directory(dir, ec) ? dir.string() : "";
  }();
  return beside.empty() ? E2DC_MODEL_DIR : beside;
}

std::string defaultModelPath(const std::string& name) {
  for (const auto& e : registry())
    if (name == e.name) return e.modelFile ? modelDirectory() + "/" + e.modelFile : "";
  return "";
}

std::vector<std::string> taskNames() {
  std::vector<std::string> names;
  for (const auto& e : registry()) names.push_back(e.name);
  return names;
}

std::unique_ptr<Task> makeTask(const std::string& name, const std::string& modelPath,
                               std::string* error) {
  for (const auto& e : registry()) {
    if (name != e.name) continue;
    if (!e.modelFile) {
      if (!modelPath.empty()) {
        if (error) *error = "task '" + name + "' reads no model file (got '" + modelPath + "')";
        return nullptr;
      }
      return e.makeFree();
    }
    const std::string path = modelPath.empty() ? defaultModelPath(name) : modelPath;
    MjModelPtr model = loadModel(path, error);
    if (!model) return nullptr;
    return e.make(std::move(model), error);
  }
  if (error) {
    std::string known;
    for (const auto& n : taskNames()) known += (known.empty() ? "" : ", ") + n;
    *error = "unknown task '" + name + "' (known: " + known + ")";
  }
  return nullptr;
}

}  // namespace sim
}  // namespace e2dc
