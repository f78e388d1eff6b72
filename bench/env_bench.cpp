// Env-step throughput of every registered task; a MuJoCo task against raw MuJoCo on its model.
//   BM_RawMjStep/<task>: frameSkip x mj_step per iteration (one env step's worth of physics).
//   BM_EnvStep/<task>:   Task::step, timed in chunks that alternate with the same physics done
//                        raw, so both see the same machine load; reports env_steps_per_s,
//                        raw_steps_per_s and overhead = env time / raw time - 1. A task of
//                        another engine (Box2D) has no raw twin: env_steps_per_s only.
// Both use the same cyclic stream of uniformly random actions and reset where the task's
// episodes end (the raw side with mj_resetData + mj_forward). The task layer's goal: overhead
// below 10%.
// No main() here: the bench executable's main lives in another file.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/mujoco_task.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace sim {
namespace {

constexpr int kActionCycle = 4096;  // env steps of pre-drawn actions, used cyclically
constexpr int kChunk = 32;          // env steps per timed chunk in BM_EnvStep

// A task, its raw twin (own mjData on the same model) and the action stream.
struct Bench {
  std::unique_ptr<MujocoTask> task;
  MjDataPtr raw;
  std::vector<double> actions;  // kActionCycle x actDim, in [-1, 1]
  std::vector<double> obs;
  Rng rng{1};
  int cursor = 0;
  std::string error;

  explicit Bench(const std::string& name) {
    std::unique_ptr<Task> t = makeTask(name, "", &error);
    auto* m = dynamic_cast<MujocoTask*>(t.get());
    if (!m) {
      if (error.empty()) error = name + " is not a MuJoCo task";
      return;
    }
    t.release();
    task.reset(m);
    raw.reset(mj_makeData(task->model()));
    const TaskSpec& s = task->spec();
    Rng draw(7);
    actions.resize(static_cast<size_t>(kActionCycle) * s.actDim);
    for (auto& a : actions) a = draw.uniform(-1.0, 1.0);
    obs.resize(s.obsDim);
    task->reset(rng, obs.data());
    resetRaw();
  }

  const double* nextAction() {
    const double* a = actions.data() + static_cast<size_t>(cursor) * task->spec().actDim;
    cursor = (cursor + 1) % kActionCycle;
    return a;
  }

  // One env step; returns whether the episode ended (and resets it).
  bool envStep(const double* a) {
    StepResult r;
    task->step(a, task->spec().actDim, obs.data(), &r, &error);
    if (r.terminated || r.truncated) {
      task->reset(rng, obs.data());
      return true;
    }
    return false;
  }

  // The same physics without the task: scale to the ctrl range, frameSkip x mj_step.
  void rawStep(const double* a) {
    const mjModel* m = task->model();
    mjData* d = raw.get();
    for (int i = 0; i < m->nu; ++i) {
      const double lo = m->actuator_ctrlrange[2 * i], hi = m->actuator_ctrlrange[2 * i + 1];
      d->ctrl[i] = lo + 0.5 * (a[i] + 1.0) * (hi - lo);
    }
    for (int k = 0; k < task->mujocoSpec().frameSkip; ++k) mj_step(m, d);
  }

  void resetRaw() {
    mj_resetData(task->model(), raw.get());
    mj_forward(task->model(), raw.get());
  }
};

void rawMjStep(benchmark::State& state, const std::string& name) {
  Bench b(name);
  if (!b.task) {
    state.SkipWithError(b.error.c_str());
    return;
  }
  const int maxSteps = b.task->spec().maxSteps;
  int episodeStep = 0;
  for (auto _ : state) {
    b.rawStep(b.nextAction());
    // Without the task there is no termination; restart at the time limit.
    if (++episodeStep == maxSteps) {
      b.resetRaw();
      episodeStep = 0;
    }
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["raw_steps_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["mj_steps_per_s"] =
      benchmark::Counter(n * b.task->mujocoSpec().frameSkip, benchmark::Counter::kIsRate);
}

void envStep(benchmark::State& state, const std::string& name) {
  using Clock = std::chrono::steady_clock;
  Bench b(name);
  if (!b.task) {
    state.SkipWithError(b.error.c_str());
    return;
  }
  double envSeconds = 0.0, rawSeconds = 0.0;
  long long episodes = 0;
  const double* chunk[kChunk];
  bool ended[kChunk];
  for (auto _ : state) {
    for (int c = 0; c < kChunk; ++c) chunk[c] = b.nextAction();
    const auto t0 = Clock::now();
    for (int c = 0; c < kChunk; ++c) ended[c] = b.envStep(chunk[c]);
    const auto t1 = Clock::now();
    // The raw twin replays the chunk and restarts where the task's episodes ended.
    for (int c = 0; c < kChunk; ++c) {
      b.rawStep(chunk[c]);
      if (ended[c]) b.resetRaw();
    }
    const auto t2 = Clock::now();
    const double env = std::chrono::duration<double>(t1 - t0).count();
    envSeconds += env;
    rawSeconds += std::chrono::duration<double>(t2 - t1).count();
    for (int c = 0; c < kChunk; ++c) episodes += ended[c];
    state.SetIterationTime(env);
  }
  const double steps = static_cast<double>(state.iterations()) * kChunk;
  state.SetItemsProcessed(static_cast<int64_t>(steps));
  state.counters["env_steps_per_s"] = steps / envSeconds;
  state.counters["raw_steps_per_s"] = steps / rawSeconds;
  state.counters["overhead"] = envSeconds / rawSeconds - 1.0;
  state.counters["episodes"] = static_cast<double>(episodes);
}

// Task::step alone, in the same chunks, for a task with no raw twin (another engine's).
void plainEnvStep(benchmark::State& state, const std::string& name) {
  using Clock = std::chrono::steady_clock;
  std::string error;
  std::unique_ptr<Task> task = makeTask(name, "", &error);
  if (!task) {
    state.SkipWithError(error.c_str());
    return;
  }
  const TaskSpec& s = task->spec();
  Rng rng{1}, draw(7);
  std::vector<double> actions(static_cast<size_t>(kActionCycle) * s.actDim), obs(s.obsDim);
  for (auto& a : actions) a = draw.uniform(-1.0, 1.0);
  task->reset(rng, obs.data());
  double envSeconds = 0.0;
  long long episodes = 0;
  int cursor = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (int c = 0; c < kChunk; ++c) {
      StepResult r;
      task->step(actions.data() + static_cast<size_t>(cursor) * s.actDim, s.actDim, obs.data(), &r,
                 &error);
      cursor = (cursor + 1) % kActionCycle;
      if (r.terminated || r.truncated) {
        task->reset(rng, obs.data());
        ++episodes;
      }
    }
    const double env = std::chrono::duration<double>(Clock::now() - t0).count();
    envSeconds += env;
    state.SetIterationTime(env);
  }
  const double steps = static_cast<double>(state.iterations()) * kChunk;
  state.SetItemsProcessed(static_cast<int64_t>(steps));
  state.counters["env_steps_per_s"] = steps / envSeconds;
  state.counters["episodes"] = static_cast<double>(episodes);
}

// One BM_RawMjStep/<task> and one BM_EnvStep/<task> per registered MuJoCo task, raw first; one
// BM_EnvStep/<task> per task of another engine.
const bool kRegistered = [] {
  for (const std::string& name : taskNames()) {
    std::string error;
    const std::unique_ptr<Task> probe = makeTask(name, "", &error);
    if (probe && !dynamic_cast<const MujocoTask*>(probe.get())) {
      benchmark::RegisterBenchmark(("BM_EnvStep/" + name).c_str(), plainEnvStep, name)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
      continue;
    }
    benchmark::RegisterBenchmark(("BM_RawMjStep/" + name).c_str(), rawMjStep, name)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_EnvStep/" + name).c_str(), envStep, name)
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace sim
}  // namespace e2dc
