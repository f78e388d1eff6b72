// e2dc_task_info: prints a task's dimensions and timing, and optionally runs random actions to
// show its returns and speed.
//   e2dc_task_info --list
//   e2dc_task_info --task NAME [--model PATH] [--rollout N] [--seed S]
// Exit status: 0 on success, 1 when the task cannot be made, 2 on a bad command line.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/task.h"
#include "e2dc/util/rng.h"

namespace {

const char* kUsage =
    "usage: e2dc_task_info --list\n"
    "       e2dc_task_info --task NAME [--model PATH] [--rollout N] [--seed S]\n"
    "  --list         list the task names\n"
    "  --task NAME    print nq, nv, nu, observation and action sizes, timestep, frame skip, dt\n"
    "  --model PATH   use this MJCF file (same joints and actuators) instead of the task's own\n"
    "  --rollout N    run N env steps of uniformly random actions in [-1, 1], resetting when an\n"
    "                 episode ends; print the returns, the episode count and env steps/s\n"
    "  --seed S       seed for the reset noise and the actions (default 0)\n";

struct Options {
  bool list = false;
  std::string task;
  std::string model;
  long long rollout = 0;
  unsigned long long seed = 0;
};

int usageError(const std::string& message) {
  std::fprintf(stderr, "e2dc_task_info: %s\n%s", message.c_str(), kUsage);
  return 2;
}

// Parses a whole non-negative integer; false if text is not one.
bool parseCount(const std::string& text, unsigned long long* value) {
  if (text.empty() || text[0] == '-' || text[0] == '+') return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtoull(text.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0';
}

// Returns 0 and fills opts, or the exit status of a bad command line (after printing why).
int parseArgs(int argc, char** argv, Options* opts, bool* help) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      *help = true;
      return 0;
    }
    if (flag == "--list") {
      opts->list = true;
      continue;
    }
    if (flag != "--task" && flag != "--model" && flag != "--rollout" && flag != "--seed") {
      return usageError("unknown flag '" + flag + "'");
    }
    if (i + 1 >= argc) return usageError("flag '" + flag + "' needs a value");
    const std::string value = argv[++i];
    unsigned long long n = 0;
    if (flag == "--task") {
      opts->task = value;
    } else if (flag == "--model") {
      if (value.empty()) return usageError("--model needs a file path");
      opts->model = value;
    } else if (flag == "--rollout") {
      if (!parseCount(value, &n) || n == 0 || n > 1000000000ULL) {
        return usageError("bad value '" + value + "' for --rollout (a step count, 1 to 1e9)");
      }
      opts->rollout = static_cast<long long>(n);
    } else {
      if (!parseCount(value, &n)) {
        return usageError("bad value '" + value + "' for --seed (a non-negative integer)");
      }
      opts->seed = n;
    }
  }
  if (!opts->list && opts->task.empty()) return usageError("give --task NAME or --list");
  return 0;
}

void printSpec(const e2dc::sim::TaskSpec& s, const std::string& model) {
  std::printf("task        %s\n", s.name.c_str());
  std::printf("model       %s\n",
              model.empty() ? "(none: the task reads no model file)" : model.c_str());
  std::printf("nq          %d\n", s.nq);
  std::printf("nv          %d\n", s.nv);
  std::printf("nu          %d\n", s.nu);
  std::printf("obs_dim     %d\n", s.obsDim);
  std::printf("act_dim     %d\n", s.actDim);
  std::printf("timestep    %g\n", s.timestep);
  std::printf("frame_skip  %d\n", s.frameSkip);
  std::printf("dt          %g\n", s.dt);
  std::printf("max_steps   %d\n", s.maxSteps);
}

// Runs random actions; returns false (after printing why) if the task refuses a step.
bool rollout(e2dc::sim::Task* task, long long steps, unsigned long long seed) {
  const e2dc::sim::TaskSpec& s = task->spec();
  e2dc::Rng rng(seed), actions(seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<double> obs(s.obsDim), a(s.actDim);
  std::vector<double> returns;
  int terminated = 0, truncated = 0, diverged = 0;
  double episodeReturn = 0.0;
  int episodeSteps = 0;
  std::string error;
  const auto start = std::chrono::steady_clock::now();
  task->reset(rng, obs.data());
  for (long long k = 0; k < steps; ++k) {
    for (auto& v : a) v = actions.uniform(-1.0, 1.0);
    e2dc::sim::StepResult r;
    if (!task->step(a.data(), s.actDim, obs.data(), &r, &error)) {
      std::fprintf(stderr, "e2dc_task_info: step refused: %s\n", error.c_str());
      return false;
    }
    episodeReturn += r.reward;
    ++episodeSteps;
    if (r.terminated || r.truncated) {
      returns.push_back(episodeReturn);
      terminated += r.terminated;
      truncated += r.truncated;
      diverged += r.diverged;
      episodeReturn = 0.0;
      episodeSteps = 0;
      task->reset(rng, obs.data());
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("rollout     %lld env steps, seed %llu, uniformly random actions\n", steps, seed);
  std::printf("episodes    %zu finished (%d terminated, %d truncated, %d diverged)\n",
              returns.size(), terminated, truncated, diverged);
  const size_t shown = std::min<size_t>(returns.size(), 10);
  for (size_t i = 0; i < shown; ++i) std::printf("return[%zu]   %.6g\n", i, returns[i]);
  if (returns.size() > shown) std::printf("...         (%zu more)\n", returns.size() - shown);
  if (!returns.empty()) {
    double sum = 0.0;
    for (double r : returns) sum += r;
    std::printf("return mean %.6g  min %.6g  max %.6g\n", sum / returns.size(),
                *std::min_element(returns.begin(), returns.end()),
                *std::max_element(returns.begin(), returns.end()));
  }
  if (episodeSteps > 0) {
    std::printf("unfinished  %.6g over %d steps\n", episodeReturn, episodeSteps);
  }
  std::printf("env_steps/s %.0f\n", steps / seconds);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options opts;
  bool help = false;
  if (const int status = parseArgs(argc, argv, &opts, &help)) return status;
  if (help) {
    std::printf("%s", kUsage);
    return 0;
  }
  if (opts.list) {
    for (const auto& name : e2dc::sim::taskNames()) std::printf("%s\n", name.c_str());
    if (opts.task.empty()) return 0;
  }
  std::string error;
  std::unique_ptr<e2dc::sim::Task> task = e2dc::sim::makeTask(opts.task, opts.model, &error);
  if (!task) {
    std::fprintf(stderr, "e2dc_task_info: %s\n", error.c_str());
    return 1;
  }
  // The registry picks the default file (ant_contact shares ant.xml), so only its folder is known.
  const std::string model =
      opts.model.empty() ? e2dc::sim::defaultModelPath(opts.task) : opts.model;
  printSpec(task->spec(), model);
  if (opts.rollout > 0 && !rollout(task.get(), opts.rollout, opts.seed)) return 1;
  return 0;
}
