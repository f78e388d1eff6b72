// Learner update, GEMM reference and UCB decision benchmarks at the paper's settings.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "e2dc/nn/matmul.h"
#include "e2dc/nn/matrix.h"
#include "e2dc/rl/actor.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/rl/twin_pipelines.h"
#include "e2dc/util/aligned_vector.h"
#include "e2dc/util/threads.h"
#include "e2dc/util/time_split.h"
#include "flops.h"

extern "C" char** environ;

namespace {

using e2dc::Rng;
using namespace e2dc::rl;

struct Dims {
  const char* name;
  int obs, act;
};
const Dims kDims[] = {{"halfcheetah", 17, 6}, {"humanoid", 376, 17}};

const e2dc::nn::Precision kPrecisions[] = {e2dc::nn::Precision::kFloat,
                                           e2dc::nn::Precision::kBfloat16};

// 1 and 2 threads, and every core (threads: auto) where the machine has more.
std::vector<int64_t> threadCounts() {
  std::vector<int64_t> t = {1, 2};
  if (e2dc::hardwareThreads() > 2) t.push_back(e2dc::hardwareThreads());
  return t;
}

LearnerConfig paperConfig(const Dims& d, int threads) {
  LearnerConfig c;
  applyVariant(Variant::kE2dc, &c, nullptr);
  c.obsDim = d.obs;
  c.actDim = d.act;
  c.threads = threads;
  return c;
}

// Network and batch sizes below the paper's.
struct Sizes {
  int hidden, embed, batch, quantiles;
};
LearnerConfig withSizes(LearnerConfig c, const Sizes& s) {
  c.hidden = s.hidden;
  c.embedDim = s.embed;
  c.batchSize = s.batch;
  c.numQuantiles = s.quantiles;
  return c;
}

}  // namespace

std::string updateStageKey(UpdateStage s) {
  std::string k = updateStageName(s);
  std::replace(k.begin(), k.end(), ' ', '_');
  return k;
}

namespace {

// Runs updates of a learner with config c on a replay of random transitions while the state
// lasts, and reports updates/s, the FLOP rate and where one update's time goes (counters
// "<stage>_ms" and "<stage>_products_ms" per UpdateStage, "products_ms" and "other_ms").
// tileRows >= 0 sets the critics' row tiles (Learner::setCriticTileRows), twins >= 0 the twin
// pipelines (Learner::setTwinPipelines).
void runUpdates(benchmark::State& state, const LearnerConfig& c, int tileRows = -1,
                int twins = -1) {
  Learner<float> learner(c);
  if (tileRows >= 0) learner.setCriticTileRows(tileRows);
  if (twins >= 0) learner.setTwinPipelines(twins != 0);
  ReplayBuffer replay(c.obsDim, c.actDim, 4096);
  Rng rng(1);
  std::vector<float> o(c.obsDim), a(c.actDim), n(c.obsDim);
  for (int i = 0; i < 4096; ++i) {
    for (auto& v : o) v = static_cast<float>(rng.normal());
    for (auto& v : a) v = static_cast<float>(rng.uniform(-1, 1));
    for (auto& v : n) v = static_cast<float>(rng.normal());
    replay.add(o.data(), c.obsDim, a.data(), c.actDim, static_cast<float>(rng.normal()), n.data(),
               c.obsDim, false, nullptr);
  }
  Batch<float> batch;
  replay.reserveBatch(c.batchSize);
  e2dc::TimeSplit& split = e2dc::timeSplit();
  split.reset();
  split.enabled = true;
  for (auto _ : state) {
    replay.sample(c.batchSize, rng, &batch);
    benchmark::DoNotOptimize(learner.update(batch));
  }
  split.enabled = false;
  const double flops = e2dc::bench::updateFlops(c);
  state.counters["updates_per_s"] =
      benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP_per_update"] = flops / 1e9;
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  const double perUpdateMs = 1e3 / std::max<double>(1, static_cast<double>(state.iterations()));
  double total = 0, products = 0;
  for (int i = 0; i < static_cast<int>(UpdateStage::kCount); ++i) {
    const std::string name = updateStageKey(static_cast<UpdateStage>(i));
    state.counters[name + "_ms"] = split.stageSeconds[i] * perUpdateMs;
    state.counters[name + "_products_ms"] = split.productSeconds[i] * perUpdateMs;
    total += split.stageSeconds[i];
    products += split.productSeconds[i];
  }
  state.counters["products_ms"] = products * perUpdateMs;
  state.counters["other_ms"] = (total - products) * perUpdateMs;
  split.reset();
}

// Args: dims (0 halfcheetah, 1 humanoid), threads, precision (0 float, 1 bfloat16).
void BM_LearnerUpdate(benchmark::State& state) {
  const Dims& d = kDims[state.range(0)];
  const int threads = static_cast<int>(state.range(1));
  e2dc::setThreads(threads);
  LearnerConfig c = paperConfig(d, threads);
  c.precision = kPrecisions[state.range(2)];
  runUpdates(state, c);
  state.SetLabel(std::string(d.name) + " threads " + std::to_string(threads) + " " +
                 precisionName(c.precision));
  e2dc::setThreads(1);
}
BENCHMARK(BM_LearnerUpdate)
    ->ArgsProduct({{0, 1}, threadCounts(), {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

// The critics' row tiles at the paper's settings (halfcheetah dims, 2 threads): rows per tile
// (0: every layer over all rows at once), then precision (0 float, 1 bfloat16).
void BM_LearnerUpdateTiles(benchmark::State& state) {
  e2dc::setThreads(2);
  LearnerConfig c = paperConfig(kDims[0], 2);
  c.precision = kPrecisions[state.range(1)];
  const int tileRows = static_cast<int>(state.range(0));
  runUpdates(state, c, tileRows);
  state.SetLabel("halfcheetah threads 2 " + std::string(precisionName(c.precision)) +
                 " tile rows " + std::to_string(tileRows));
  e2dc::setThreads(1);
}
BENCHMARK(BM_LearnerUpdateTiles)
    ->ArgsProduct({{0, 256, 512, 1024, 2048, 4096}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

// The twin critics side by side, one per thread, against one after the other on both threads, at
// the paper's settings (halfcheetah dims, 2 threads). Args: pipelines (0 off, 1 on), precision.
void BM_LearnerUpdatePipelines(benchmark::State& state) {
  e2dc::setThreads(2);
  LearnerConfig c = paperConfig(kDims[0], 2);
  c.precision = kPrecisions[state.range(1)];
  const int twins = static_cast<int>(state.range(0));
  runUpdates(state, c, -1, twins);
  state.SetLabel("halfcheetah threads 2 " + std::string(precisionName(c.precision)) +
                 (twins ? " twin pipelines" : " twins in order"));
  e2dc::setThreads(1);
}
BENCHMARK(BM_LearnerUpdatePipelines)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

// The learning study's sizes (config/presets/quick.yaml with scripts/run_study.sh's M 8 x K 4,
// hopper dims), one thread. Arg: precision (0 float, 1 bfloat16).
void BM_LearnerUpdateStudy(benchmark::State& state) {
  e2dc::setThreads(1);
  LearnerConfig c = withSizes(paperConfig({"hopper", 11, 3}, 1), {64, 32, 128, 16});
  c.targetQuantiles = 8;
  c.targetActions = 4;
  c.precision = kPrecisions[state.range(0)];
  runUpdates(state, c);
  state.SetLabel(std::string("study sizes (hopper, H 64, B 128, N 16, M 8 x K 4) threads 1 ") +
                 precisionName(c.precision));
}
BENCHMARK(BM_LearnerUpdateStudy)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

// The Humanoid study's sizes (config/presets/medium.yaml: humanoid dims, H 128, B 256, N 32, embed
// 64, e2dc M 8 x K 8), two threads. Arg: precision (0 float, 1 bfloat16).
void BM_LearnerUpdateMedium(benchmark::State& state) {
  e2dc::setThreads(2);
  LearnerConfig c = withSizes(paperConfig(kDims[1], 2), {128, 64, 256, 32});
  c.precision = kPrecisions[state.range(0)];
  runUpdates(state, c);
  state.SetLabel(std::string("medium sizes (humanoid, H 128, B 256, N 32, M 8 x K 8) threads 2 ") +
                 precisionName(c.precision));
  e2dc::setThreads(1);
}
BENCHMARK(BM_LearnerUpdateMedium)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

// One oneDNN product of a benchmark with its operands, uniform in [-1, 1] in f32 and their bf16
// copies: A holds `blocks` blocks of (m x k), each a product's A in turn; C one block of (m x n).
struct BenchProduct {
  e2dc::nn::MatMul mm;
  e2dc::AlignedVector<unsigned char> scratch;
  e2dc::AlignedVector<float> a, b, c;
  e2dc::AlignedVector<uint16_t> ab, bb;
  bool bf16 = false;

  BenchProduct(const e2dc::nn::MatMulShape& s, int blocks, Rng& rng)
      : mm(s), bf16(s.precision == e2dc::nn::Precision::kBfloat16) {
    scratch.resize(mm.scratchpadBytes() + 64);
    a.resize(static_cast<size_t>(blocks) * s.m * s.k);
    b.resize(static_cast<size_t>(s.k) * s.n);
    c.assign(static_cast<size_t>(s.m) * s.n, 0.0f);
    for (auto& v : a) v = static_cast<float>(rng.uniform(-1, 1));
    for (auto& v : b) v = static_cast<float>(rng.uniform(-1, 1));
    ab.resize(a.size());
    bb.resize(b.size());
    e2dc::nn::toBfloat16(a.data(), a.size(), ab.data());
    e2dc::nn::toBfloat16(b.data(), b.size(), bb.data());
  }
  // The product on A's block `block`.
  void run(int block = 0) {
    const size_t off = static_cast<size_t>(block) * mm.shape().m * mm.shape().k;
    const void* pa = bf16 ? static_cast<const void*>(ab.data() + off) : a.data() + off;
    const void* pb = bf16 ? static_cast<const void*>(bb.data()) : b.data();
    mm.run(pa, pb, nullptr, c.data(), scratch.data());
  }
};

// The update's dominant product, the merge layer's (B*N x H) by (H x H) = 16384x256x256, as the
// yardsticks: Eigen's float GEMM (its own parallel GEMM) and oneDNN's matmul in f32 and bf16 (the
// kernels nn::Linear runs), with the weights as nn::Linear stores them (out x in, transposed for
// the product) and row-major (in x out); the summary's yardstick is the faster of the two. Args:
// library (0 Eigen, 1 oneDNN f32, 2 oneDNN bf16), threads, layout (0 transposed, 1 row-major).
void BM_Gemm(benchmark::State& state) {
  const int lib = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const bool rowMajor = state.range(2) == 1;
  e2dc::setThreads(threads);
  const int rows = 256 * 64, H = 256;
  e2dc::nn::RowMat<float> X = e2dc::nn::RowMat<float>::Random(rows, H);
  e2dc::nn::RowMat<float> W = e2dc::nn::RowMat<float>::Random(H, H);
  e2dc::nn::RowMat<float> Y(rows, H);
  std::string label = "16384x256 * 256x256 threads " + std::to_string(threads);
  if (lib == 0) {
    Eigen::setNbThreads(threads);
    for (auto _ : state) {
      if (rowMajor)
        Y.noalias() = X * W;
      else
        Y.noalias() = X * W.transpose();
      benchmark::DoNotOptimize(Y.data());
    }
    Eigen::setNbThreads(1);
    label += " Eigen";
  } else {
    e2dc::nn::MatMulShape s;
    s.m = rows, s.k = H, s.n = H, s.transB = !rowMajor;
    s.precision = lib == 2 ? e2dc::nn::Precision::kBfloat16 : e2dc::nn::Precision::kFloat;
    Rng rng(5);
    BenchProduct p(s, 1, rng);
    for (auto _ : state) {
      p.run();
      benchmark::DoNotOptimize(p.c.data());
    }
    const e2dc::nn::MatMul& mm = p.mm;
    label += std::string(" oneDNN ") + (lib == 2 ? "bf16 " : "f32 ") + mm.implementation();
  }
  label += rowMajor ? " W row-major" : " W transposed";
  const double flops = 2.0 * rows * H * H;
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(label);
  e2dc::setThreads(1);
}
BENCHMARK(BM_Gemm)
    ->ArgsProduct({{0, 1, 2}, threadCounts(), {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

// The critic's products in each memory layout oneDNN can take them, at the shapes the update runs:
// a row tile of 1024 rows on one thread (the twin pipelines) and a whole pass of 16384 rows on two.
// Args: product (0: y = x W^T with K = 256, 1: the same with the tau embedding's K = 64, 2: dx = dy
// W, 3: the weight gradient dW += dy^T x, 256 x rows x 256), layout (0: B transposed / for 3 A
// transposed, as the data lies in the update; 1: B / A as row-major (K, N) / (M, K)), precision,
// size (0: 1024 rows on 1 thread, 1: 16384 rows on 2 threads).
void BM_GemmLayout(benchmark::State& state) {
  const int product = static_cast<int>(state.range(0));
  const bool transposed = state.range(1) == 0;
  const bool bf16 = state.range(2) == 1;
  const bool big = state.range(3) == 1;
  const int threads = big ? 2 : 1, rows = big ? 16384 : 1024, H = 256;
  e2dc::setThreads(threads);
  e2dc::nn::MatMulShape s;
  if (product == 3) {
    s.m = H, s.k = rows, s.n = H, s.transA = transposed, s.accumulate = true;
  } else {
    s.m = rows, s.k = product == 1 ? 64 : H, s.n = H, s.transB = transposed;
  }
  s.precision = bf16 ? e2dc::nn::Precision::kBfloat16 : e2dc::nn::Precision::kFloat;
  Rng rng(3);
  BenchProduct p(s, 1, rng);
  for (auto _ : state) {
    p.run();
    benchmark::DoNotOptimize(p.c.data());
  }
  const double flops = 2.0 * s.m * s.n * s.k;
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  static const char* kNames[] = {"x W^T", "x W^T (K 64)", "dy W", "dy^T x"};
  state.SetLabel(std::string(kNames[product]) + (transposed ? " transposed" : " row-major") +
                 (bf16 ? " bf16 " : " f32 ") + std::to_string(s.m) + "x" + std::to_string(s.k) +
                 "x" + std::to_string(s.n) + " threads " + std::to_string(threads) + " " +
                 p.mm.implementation());
  e2dc::setThreads(1);
}
BENCHMARK(BM_GemmLayout)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5)
    ->UseRealTime();

// What the update's critic products can reach on two threads: the twin pipelines' shape, two
// one-thread products of a 1024-row tile (x W^T, 1024x256x256) side by side, each over the 16
// tiles of a 16384-row pass. Args: precision, layout (0 W transposed, 1 row-major).
void BM_GemmTwinTiles(benchmark::State& state) {
  const bool bf16 = state.range(0) == 1;
  const bool rowMajor = state.range(1) == 1;
  const int rows = 1024, H = 256, tiles = 16;
  e2dc::setThreads(2);
  e2dc::nn::MatMulShape s;
  s.m = rows, s.k = H, s.n = H, s.transB = !rowMajor;
  s.precision = bf16 ? e2dc::nn::Precision::kBfloat16 : e2dc::nn::Precision::kFloat;
  std::unique_ptr<BenchProduct> twin[2];
  Rng rng(4);
  for (auto& t : twin) {
    e2dc::ScopedThreads one(1);  // each a one-thread product
    t = std::make_unique<BenchProduct>(s, tiles, rng);
  }
  auto pass = [&](int i) {
    for (int k = 0; k < tiles; ++k) twin[i]->run(k);
  };
  for (auto _ : state) {
    e2dc::rl::forTwins(true, pass);
    benchmark::DoNotOptimize(twin[0]->c.data());
    benchmark::DoNotOptimize(twin[1]->c.data());
  }
  const double flops = 2 * 2.0 * rows * tiles * H * H;
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string("two 1-thread 1024x256x256 products side by side ") +
                 (bf16 ? "bf16" : "f32") + (rowMajor ? " W row-major" : " W transposed"));
  e2dc::setThreads(1);
}
BENCHMARK(BM_GemmTwinTiles)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->UseRealTime();

// The agent's decision (humanoid dims, one thread); with range(0) = 1, while a learner runs
// updates on every core in another process (this binary's halfcheetah float update benchmark), as
// learner_node does beside the agent and the simulator. Counters: the mean and the 99th percentile
// and worst latency (us).
void BM_UcbDecision(benchmark::State& state) {
  const bool underLoad = state.range(0) == 1;
  e2dc::setThreads(1);
  const Dims& d = kDims[1];
  LearnerConfig c = paperConfig(d, 1);
  ActorConfig ac;
  applyVariant(Variant::kE2dc, nullptr, &ac);
  Actor actor(c, ac);
  Rng rng(2);
  std::vector<float> obs(d.obs);
  for (auto& v : obs) v = static_cast<float>(rng.normal());
  pid_t load = -1;
  const int loadThreads = e2dc::hardwareThreads();
  if (underLoad) {
    // As train.launch starts learner_node: at nice 10 (see launch/train.launch).
    char exe[4096] = {0};
    if (readlink("/proc/self/exe", exe, sizeof(exe) - 1) <= 0) {
      state.SkipWithError("cannot find this executable");
      return;
    }
    const std::string filter =
        "--benchmark_filter=BM_LearnerUpdate/0/" + std::to_string(loadThreads) + "/0/";
    std::string minTime = "--benchmark_min_time=600";
    char* argv[] = {const_cast<char*>("nice"),
                    const_cast<char*>("-n"),
                    const_cast<char*>("10"),
                    exe,
                    const_cast<char*>(filter.c_str()),
                    const_cast<char*>(minTime.c_str()),
                    nullptr};
    posix_spawn_file_actions_t io;
    posix_spawn_file_actions_init(&io);
    posix_spawn_file_actions_addopen(&io, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&io, 2, "/dev/null", O_WRONLY, 0);
    if (posix_spawnp(&load, "nice", &io, nullptr, argv, environ) != 0) load = -1;
    posix_spawn_file_actions_destroy(&io);
    if (load < 0) {
      state.SkipWithError("could not start the learner process");
      return;
    }
    std::this_thread::sleep_for(std::chrono::seconds(4));  // its learner is built and updating
  }
  std::vector<double> us;
  us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(actor.act(obs.data(), rng).chosen);
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  if (load > 0) {
    kill(load, SIGKILL);
    waitpid(load, nullptr, 0);
  }
  std::sort(us.begin(), us.end());
  const double flops = e2dc::bench::decisionFlops(c, ac);
  state.counters["GFLOP_per_decision"] = flops / 1e9;
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["p99_us"] = us.empty() ? 0 : us[us.size() * 99 / 100];
  state.counters["max_us"] = us.empty() ? 0 : us.back();
  state.counters["load_threads"] = underLoad ? loadThreads : 0;
  state.SetLabel(underLoad ? "humanoid L 12 N 64, a learner updating on every core beside it"
                           : "humanoid L 12 N 64");
}
BENCHMARK(BM_UcbDecision)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0)
    ->UseRealTime();

}  // namespace
