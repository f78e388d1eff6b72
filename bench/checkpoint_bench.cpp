// Checkpoint cost for a large replay buffer: how long the training thread is held and how much
// memory a save adds on top of the buffer it writes.
// Args: dims (0 hopper obs 11 / act 3, 1 humanoid obs 376 / act 17), transitions in the buffer,
// and 0 for the blocking save (the trainer's, and learner_node's at shutdown) or 1 for the
// background one (learner_node's periodic one; the time is until the files are in place).
// E2DC_BENCH_TRANSITIONS replaces the transition count (e.g. 1000000 for a 3 GB humanoid buffer);
// E2DC_BENCH_DIR is where the checkpoint goes (default /tmp; it is removed afterwards).
// Counters: file_MB, MB_per_s, stall_ms (what the calling thread is held: the whole save, or
// startCheckpoint), extra_peak_MB (the resident peak during the save above the resident size
// before it, from /proc/self/status VmHWM after resetting it through /proc/self/clear_refs).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/train/learner_loop.h"
#include "e2dc/util/rng.h"

namespace {

using e2dc::train::LearnerLoop;

struct Dims {
  const char* name;
  int obs, act;
};
const Dims kDims[] = {{"hopper", 11, 3}, {"humanoid", 376, 17}};

// Kilobytes of a /proc/self/status field (VmRSS, VmHWM).
double statusKb(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string key = std::string(field) + ":";
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::atof(line.c_str() + key.size());
  return 0;
}

// Resets VmHWM to the current resident size (Linux 4.0+), so it measures the next peak only.
void resetPeak() {
  std::ofstream("/proc/self/clear_refs") << "5";
}

std::string benchDir() {
  const char* d = std::getenv("E2DC_BENCH_DIR");
  return d && *d ? d : "/tmp";
}

int64_t transitions(const benchmark::State& state) {
  const char* n = std::getenv("E2DC_BENCH_TRANSITIONS");
  return n && *n ? std::atoll(n) : state.range(1);
}

// A loop at the paper's e2dc settings whose replay holds `n` random transitions.
std::unique_ptr<LearnerLoop> filledLoop(const Dims& d, int64_t n, const std::string& path,
                                        std::string* error) {
  e2dc::train::Settings s;
  if (!e2dc::train::settingsFrom({{"variant", "e2dc"},
                                  {"obs_dim", std::to_string(d.obs)},
                                  {"act_dim", std::to_string(d.act)},
                                  {"threads", "1"},
                                  {"replay_capacity", std::to_string(n)},
                                  {"checkpoint", path}},
                                 e2dc::train::kLearnerNode, &s, error))
    return nullptr;
  std::remove(path.c_str());
  auto loop = LearnerLoop::create(s, nullptr, error);
  if (!loop) return nullptr;
  e2dc::Rng rng(1);
  std::vector<float> o(d.obs), a(d.act), x(d.obs);
  for (int64_t i = 0; i < n; ++i) {
    for (auto& v : o) v = static_cast<float>(rng.normal());
    for (auto& v : a) v = static_cast<float>(rng.uniform(-1, 1));
    for (auto& v : x) v = static_cast<float>(rng.normal());
    e2dc::train::TransitionView t;
    t.obs = o.data();
    t.obsSize = o.size();
    t.action = a.data();
    t.actionSize = a.size();
    t.reward = rng.normal();
    t.nextObs = x.data();
    t.nextObsSize = x.size();
    t.terminal = i % 1000 == 999;
    if (!loop->add(t, error)) return nullptr;
  }
  return loop;
}

void removeFiles(const std::string& path) {
  for (const char* ext : {"", ".weights", ".yaml"}) std::remove((path + ext).c_str());
}

// range(2): 0 the blocking save, 1 the background one (start, then wait for the writer).
void BM_Checkpoint(benchmark::State& state) {
  const Dims& d = kDims[state.range(0)];
  const int64_t n = transitions(state);
  const bool background = state.range(2) == 1;
  const std::string path = benchDir() + "/e2dc_checkpoint_bench.ckpt";
  std::string error;
  auto loop = filledLoop(d, n, path, &error);
  if (!loop) {
    state.SkipWithError(error.c_str());
    return;
  }
  double extraPeakMb = 0, stallMs = 0;
  for (auto _ : state) {
    const double before = statusKb("VmRSS");
    resetPeak();
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok =
        background ? loop->startCheckpoint({}, 0, &error) : loop->saveCheckpoint({}, 0, &error);
    stallMs = std::max(
        stallMs,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!ok || (background && !loop->finishCheckpoint(&error))) {
      state.SkipWithError(error.c_str());
      break;
    }
    extraPeakMb = std::max(extraPeakMb, (statusKb("VmHWM") - before) / 1024);
  }
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  const double mb = static_cast<double>(f.tellg()) / 1e6;
  removeFiles(path);
  state.counters["file_MB"] = mb;
  state.counters["MB_per_s"] =
      benchmark::Counter(mb, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["extra_peak_MB"] = extraPeakMb;
  state.counters["stall_ms"] = stallMs;
  state.SetLabel(std::string(d.name) + " " + std::to_string(n) + " transitions " +
                 (background ? "background" : "blocking"));
}
BENCHMARK(BM_Checkpoint)
    ->ArgsProduct({{0}, {1000000}, {0, 1}})
    ->ArgsProduct({{1}, {100000}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

}  // namespace
