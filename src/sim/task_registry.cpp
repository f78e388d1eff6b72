// The registry of tasks by name (sim/task_registry.h): one list, filled by TaskRegistrar objects at
// static initialisation (the core's in core_tasks.cpp) and while loadTaskLibraries opens a library.
#include "e2dc/sim/task_registry.h"

#include <dlfcn.h>
#include <link.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>

namespace e2dc {
namespace sim {

// Defined in core_tasks.cpp beside the core's registrars: calling it makes a static link of the
// core keep that file, and so its registrars (a shared core runs them in any case).
int coreTaskCount();

namespace {

struct Registered {
  TaskInfo info;
  std::string origin;
  TaskFactory make;
};

struct Registry {
  std::mutex mutex;
  std::vector<Registered> tasks;
  std::set<std::string> libraries;  // canonical paths of the libraries loaded
};

Registry& registry() {
  static Registry r;
  return r;
}

// While loadTaskLibraries opens a library on this thread: what its registrars did.
struct LibraryLoad {
  std::string path;
  int registered = 0;
  std::vector<std::string> refusals;
};
thread_local LibraryLoad* currentLoad = nullptr;

std::mutex& loadMutex() {
  static std::mutex m;
  return m;
}

bool validName(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

void linkCoreTasks() {
  static const int count = coreTaskCount();
  (void)count;
}

bool find(const std::string& name, Registered* out) {
  linkCoreTasks();
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const Registered& e : r.tasks) {
    if (e.info.name != name) continue;
    if (out) *out = e;
    return true;
  }
  return false;
}

// Whether the task made for info keeps what the registration promised; else *error says how not.
bool keepsPromises(const TaskInfo& info, const std::string& origin, const TaskSpec& s,
                   std::string* error) {
  std::string why;
  if (s.name != info.name) {
    why = "its spec is named '" + s.name + "'";
  } else if (s.obsDim != info.obsDim || s.actDim != info.actDim) {
    why = "it has obs_dim " + std::to_string(s.obsDim) + " and act_dim " +
          std::to_string(s.actDim) + ", registered as " + std::to_string(info.obsDim) + " and " +
          std::to_string(info.actDim);
  } else if (!(s.dt > 0.0) || !std::isfinite(s.dt)) {
    why = "its control period dt is " + std::to_string(s.dt) + " s (must be > 0)";
  } else if (s.maxSteps <= 0) {
    why = "its time limit maxSteps is " + std::to_string(s.maxSteps) + " (must be > 0)";
  } else if (s.rewardTerms.size() > static_cast<size_t>(kMaxRewardTerms)) {
    why = "it names " + std::to_string(s.rewardTerms.size()) + " reward terms (at most " +
          std::to_string(kMaxRewardTerms) + ")";
  }
  if (why.empty()) return true;
  if (error) *error = "task '" + info.name + "' (" + origin + ") is broken: " + why;
  return false;
}

}  // namespace

bool registerTask(TaskInfo info, TaskFactory make, std::string* error) {
  auto refuse = [&](const std::string& why) {
    if (error) *error = "cannot register task '" + info.name + "': " + why;
    return false;
  };
  std::string origin = currentLoad ? currentLoad->path : "built in";
  if (!validName(info.name)) return refuse("a name has letters, digits, '_' and '-' only");
  if (info.obsDim <= 0 || info.actDim <= 0)
    return refuse("obs_dim " + std::to_string(info.obsDim) + " and act_dim " +
                  std::to_string(info.actDim) + " must both be positive");
  if (!make) return refuse("no factory");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const Registered& e : r.tasks)
    if (e.info.name == info.name)
      return refuse("the name is taken (" +
                    (e.origin == "built in" ? "built in" : "registered by " + e.origin) + ")");
  r.tasks.push_back({std::move(info), std::move(origin), std::move(make)});
  if (currentLoad) ++currentLoad->registered;
  return true;
}

TaskRegistrar::TaskRegistrar(TaskInfo info, TaskFactory make) {
  std::string error;
  if (registerTask(std::move(info), std::move(make), &error)) return;
  if (currentLoad) {
    currentLoad->refusals.push_back(error);
    return;
  }
  // A program's own tasks are registered before main: a refusal there is a programming error
  // that no caller could report.
  std::fprintf(stderr, "e2dc: %s\n", error.c_str());
  std::abort();
}

bool loadTaskLibraries(const std::string& paths, std::string* error) {
  namespace fs = std::filesystem;
  size_t start = 0;
  while (start <= paths.size()) {
    size_t end = paths.find(':', start);
    if (end == std::string::npos) end = paths.size();
    const std::string path = paths.substr(start, end - start);
    start = end + 1;
    if (path.empty()) continue;
    auto fail = [&](const std::string& why) {
      if (error) *error = "task library '" + path + "': " + why;
      return false;
    };
    // A path is taken by its canonical name; a bare file name is found as dlopen finds one
    // (LD_LIBRARY_PATH, which a sourced catkin workspace sets, then the system's folders).
    std::string target = path;
    if (path.find('/') != std::string::npos) {
      std::error_code ec;
      target = fs::canonical(path, ec).string();
      if (ec) return fail(ec.message());
    }
    std::lock_guard<std::mutex> loading(loadMutex());
    Registry& r = registry();
    {
      std::lock_guard<std::mutex> lock(r.mutex);
      if (r.libraries.count(target)) continue;
    }
    // A library the program already holds (linked in, or opened by someone else) has run its
    // registrars: opening it again registers nothing and is no error.
    if (void* held = dlopen(target.c_str(), RTLD_NOW | RTLD_NOLOAD)) {
      dlclose(held);
      std::lock_guard<std::mutex> lock(r.mutex);
      r.libraries.insert(target);
      continue;
    }
    LibraryLoad load;
    load.path = target;
    currentLoad = &load;
    // Never closed: the registered factories and the tasks they make live in it.
    void* handle = dlopen(target.c_str(), RTLD_NOW | RTLD_LOCAL);
    currentLoad = nullptr;
    if (!handle) {
      const char* why = dlerror();
      return fail(why ? why : "dlopen failed");
    }
    {
      std::lock_guard<std::mutex> lock(r.mutex);
      r.libraries.insert(target);
      // The tasks of a library found by its bare name name the file it was found as.
      struct link_map* map = nullptr;
      if (target.find('/') == std::string::npos && dlinfo(handle, RTLD_DI_LINKMAP, &map) == 0 &&
          map && map->l_name && *map->l_name) {
        for (Registered& e : r.tasks)
          if (e.origin == target) e.origin = map->l_name;
      }
    }
    if (!load.refusals.empty()) return fail(load.refusals.front());
    if (load.registered == 0)
      return fail(
          "registers no task (a task registers itself with a sim::TaskRegistrar at namespace "
          "scope: see docs/simulators.md)");
  }
  return true;
}

std::vector<TaskInfo> registeredTasks() {
  linkCoreTasks();
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<TaskInfo> out;
  for (const Registered& e : r.tasks) out.push_back(e.info);
  return out;
}

std::vector<std::string> taskNames() {
  std::vector<std::string> names;
  for (const TaskInfo& info : registeredTasks()) names.push_back(info.name);
  return names;
}

bool findTask(const std::string& name, TaskInfo* info) {
  Registered e;
  if (!find(name, &e)) return false;
  if (info) *info = e.info;
  return true;
}

std::string taskOrigin(const std::string& name) {
  Registered e;
  return find(name, &e) ? e.origin : "";
}

bool taskDims(const std::string& name, int* obsDim, int* actDim) {
  TaskInfo info;
  if (!findTask(name, &info)) return false;
  *obsDim = info.obsDim;
  *actDim = info.actDim;
  return true;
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
  TaskInfo info;
  if (!findTask(name, &info) || info.modelFile.empty()) return "";
  if (info.modelFile.front() == '/') return info.modelFile;
  return modelDirectory() + "/" + info.modelFile;
}

std::unique_ptr<Task> makeTask(const std::string& name, const std::string& modelPath,
                               std::string* error) {
  auto fail = [&](const std::string& why) -> std::unique_ptr<Task> {
    if (error) *error = why;
    return nullptr;
  };
  Registered e;
  if (!find(name, &e)) {
    std::string known;
    for (const auto& n : taskNames()) known += (known.empty() ? "" : ", ") + n;
    return fail("unknown task '" + name + "' (known: " + known +
                "; a task of another package is registered by its library: task_library)");
  }
  if (!modelPath.empty() && e.info.modelFile.empty())
    return fail("task '" + name + "' reads no model file, so model '" + modelPath +
                "' cannot replace it");
  const std::string path = modelPath.empty() ? defaultModelPath(name) : modelPath;
  std::string why;
  std::unique_ptr<Task> task = e.make(path, &why);
  if (!task) return fail(why.empty() ? "task '" + name + "' could not be made" : why);
  if (!keepsPromises(e.info, e.origin, task->spec(), error)) return nullptr;
  return task;
}

}  // namespace sim
}  // namespace e2dc
