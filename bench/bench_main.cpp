// Entry point of e2dc_bench (`make bench`): runs every benchmark, then prints one summary line per
// figure, all from this one run, so ratios compare numbers measured side by side.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "e2dc/rl/learner.h"

// The counter key of a stage of the update (bench/learner_bench.cpp).
std::string updateStageKey(e2dc::rl::UpdateStage s);

namespace {

// Keeps each run's counters by benchmark name while the console reporter prints as usual.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  struct Result {
    double realSeconds = 0;  // per iteration
    std::map<std::string, double> counters;
  };

  void ReportRuns(const std::vector<Run>& runs) override {
    benchmark::ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred || r.run_type != Run::RT_Iteration) continue;
      Result res;
      res.realSeconds = r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      for (const auto& c : r.counters) res.counters[c.first] = c.second.value;
      results[r.benchmark_name()] = res;
    }
  }

  const Result* find(const std::string& prefix) const {
    for (const auto& kv : results)
      if (kv.first.rfind(prefix, 0) == 0) return &kv.second;
    return nullptr;
  }

  std::map<std::string, Result> results;
};

double counter(const SummaryReporter::Result* r, const char* name) {
  if (!r) return 0;
  auto it = r->counters.find(name);
  return it == r->counters.end() ? 0 : it->second;
}

// One update's time as the bench's timers saw it: products and the rest, then each stage.
void printBreakdown(const SummaryReporter::Result* u) {
  using e2dc::rl::UpdateStage;
  const double products = counter(u, "products_ms"), other = counter(u, "other_ms");
  std::printf("  one update: %.2f ms of products, %.2f ms of everything else (%.0f%% products);",
              products, other, products + other > 0 ? 100 * products / (products + other) : 0.0);
  for (int i = 0; i < static_cast<int>(UpdateStage::kCount); ++i) {
    const auto s = static_cast<UpdateStage>(i);
    const std::string k = updateStageKey(s);
    const double total = counter(u, (k + "_ms").c_str());
    const double prod = counter(u, (k + "_products_ms").c_str());
    std::printf(" %s %.2f (products %.2f)%s", e2dc::rl::updateStageName(s), total, prod,
                i + 1 < static_cast<int>(UpdateStage::kCount) ? "," : "\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf("\n==== e2dc benchmark summary (one run; ratios are within this run) ====\n");
  const char* dims[] = {"halfcheetah", "humanoid"};
  const char* libs[] = {"Eigen", "oneDNN f32", "oneDNN bf16"};
  const char* precisions[] = {"float", "bfloat16"};
  const char* layouts[] = {"W transposed", "W row-major"};
  auto layoutRate = [&](int lib, int t, int layout) {
    return counter(reporter.find("BM_Gemm/" + std::to_string(lib) + "/" + std::to_string(t) + "/" +
                                 std::to_string(layout) + "/"),
                   "GFLOP_per_s");
  };
  // The yardstick: the faster layout's rate.
  auto gemmRate = [&](int lib, int t) {
    return std::max(layoutRate(lib, t, 0), layoutRate(lib, t, 1));
  };
  auto twinRate = [&](int p) {
    return std::max(
        counter(reporter.find("BM_GemmTwinTiles/" + std::to_string(p) + "/0/"), "GFLOP_per_s"),
        counter(reporter.find("BM_GemmTwinTiles/" + std::to_string(p) + "/1/"), "GFLOP_per_s"));
  };
  std::vector<int> threadCounts = {1, 2};
  if (omp_get_num_procs() > 2) threadCounts.push_back(omp_get_num_procs());
  for (int t : threadCounts)
    for (int lib = 0; lib < 3; ++lib)
      for (int layout = 0; layout < 2; ++layout)
        if (layoutRate(lib, t, layout) > 0)
          std::printf("GEMM 16384x256x256 %-11s %d thread(s) %-12s: %6.1f GFLOP/s\n", libs[lib], t,
                      layouts[layout], layoutRate(lib, t, layout));
  for (int p = 0; p < 2; ++p)
    for (int layout = 0; layout < 2; ++layout)
      if (const auto* r = reporter.find("BM_GemmTwinTiles/" + std::to_string(p) + "/" +
                                        std::to_string(layout) + "/"))
        std::printf(
            "GEMM two 1-thread 1024x256x256 tiles side by side, oneDNN %-4s %-12s: %6.1f "
            "GFLOP/s\n",
            p ? "bf16" : "f32", layouts[layout], counter(r, "GFLOP_per_s"));
  // The critic's products at a tile on one thread and a whole pass on two, by layout.
  const char* products[] = {"x W^T", "x W^T (K 64)", "dy W", "dy^T x"};
  for (int size = 0; size < 2; ++size)
    for (int p = 0; p < 2; ++p)
      for (int product = 0; product < 4; ++product) {
        const std::string key = "BM_GemmLayout/" + std::to_string(product) + "/";
        const auto* tr = reporter.find(key + "0/" + std::to_string(p) + "/" + std::to_string(size));
        const auto* rm = reporter.find(key + "1/" + std::to_string(p) + "/" + std::to_string(size));
        if (!tr || !rm) continue;
        const double a = counter(tr, "GFLOP_per_s"), b = counter(rm, "GFLOP_per_s");
        std::printf(
            "product %-13s %-4s %s: transposed operand %6.1f GFLOP/s, row-major %6.1f GFLOP/s, "
            "%.2fx\n",
            products[product], p ? "bf16" : "f32",
            size ? "16384 rows, 2 threads" : "1024 rows, 1 thread ", a, b, a > 0 ? b / a : 0.0);
      }
  for (int t : threadCounts) {
    for (int d = 0; d < 2; ++d) {
      double floatUpdates = 0;
      for (int p = 0; p < 2; ++p) {
        const auto* u = reporter.find("BM_LearnerUpdate/" + std::to_string(d) + "/" +
                                      std::to_string(t) + "/" + std::to_string(p));
        if (!u) continue;
        // The yardstick: the same-run oneDNN GEMM of the update's precision.
        const double rate = counter(u, "GFLOP_per_s"), gemm = gemmRate(1 + p, t);
        const double ups = counter(u, "updates_per_s");
        if (p == 0) floatUpdates = ups;
        std::printf(
            "update %-11s %d thread(s) %-8s: %5.2f updates/s, %.1f GFLOP/update, %6.1f GFLOP/s, "
            "%3.0f%% of the same-run oneDNN %s GEMM rate (faster layout)",
            dims[d], t, precisions[p], ups, counter(u, "GFLOP_per_update"), rate,
            gemm > 0 ? 100 * rate / gemm : 0.0, p == 0 ? "f32" : "bf16");
        if (t == 2 && twinRate(p) > 0)
          std::printf(", %3.0f%% of the twin tiles' rate", 100 * rate / twinRate(p));
        if (p == 1 && floatUpdates > 0)
          std::printf(", %.2fx the float updates/s", ups / floatUpdates);
        std::printf("\n");
        printBreakdown(u);
      }
    }
  }
  for (int p = 0; p < 2; ++p) {
    std::string line;
    for (int rows : {0, 256, 512, 1024, 2048, 4096}) {
      const auto* u = reporter.find("BM_LearnerUpdateTiles/" + std::to_string(rows) + "/" +
                                    std::to_string(p) + "/");
      if (!u) continue;
      char part[64];
      std::snprintf(part, sizeof(part), "%s %d: %.1f ms", line.empty() ? "" : ",", rows,
                    u->realSeconds * 1e3);
      line += part;
    }
    if (!line.empty())
      std::printf("update halfcheetah 2 thread(s) %-8s by critic tile rows (0: one pass)%s\n",
                  precisions[p], line.c_str());
  }
  for (int p = 0; p < 2; ++p) {
    const auto* off = reporter.find("BM_LearnerUpdatePipelines/0/" + std::to_string(p) + "/");
    const auto* on = reporter.find("BM_LearnerUpdatePipelines/1/" + std::to_string(p) + "/");
    if (!off || !on) continue;
    const double a = counter(off, "updates_per_s"), b = counter(on, "updates_per_s");
    std::printf(
        "update halfcheetah 2 thread(s) %-8s: twins one after the other %5.2f updates/s, side by "
        "side %5.2f updates/s, %.2fx\n",
        precisions[p], a, b, a > 0 ? b / a : 0.0);
  }
  for (int p = 0; p < 2; ++p) {
    const auto* u = reporter.find("BM_LearnerUpdateMedium/" + std::to_string(p));
    if (!u) continue;
    const double rate = counter(u, "GFLOP_per_s"), gemm = gemmRate(1 + p, 2);
    std::printf(
        "update at the medium sizes (humanoid, H 128) 2 thread(s) %-8s: %6.1f updates/s, %.2f "
        "GFLOP/update, %5.1f GFLOP/s, %3.0f%% of the same-run 2-thread oneDNN %s GEMM rate\n",
        precisions[p], counter(u, "updates_per_s"), counter(u, "GFLOP_per_update"), rate,
        gemm > 0 ? 100 * rate / gemm : 0.0, p == 0 ? "f32" : "bf16");
    printBreakdown(u);
  }
  for (int p = 0; p < 2; ++p) {
    const auto* u = reporter.find("BM_LearnerUpdateStudy/" + std::to_string(p));
    if (!u) continue;
    // Against the 1-thread f32 GEMM in both precisions: the study's small products gain little
    // from bf16, and float is the study's precision.
    const double rate = counter(u, "GFLOP_per_s"), gemm = gemmRate(1, 1);
    std::printf(
        "update at the study's sizes 1 thread %-8s: %6.1f updates/s, %.3f GFLOP/update, %5.1f "
        "GFLOP/s, %3.0f%% of the same-run 1-thread oneDNN f32 GEMM rate\n",
        precisions[p], counter(u, "updates_per_s"), counter(u, "GFLOP_per_update"), rate,
        gemm > 0 ? 100 * rate / gemm : 0.0);
    printBreakdown(u);
  }
  if (const auto* ucb = reporter.find("BM_UcbDecision/0")) {
    const double gemm1 = gemmRate(1, 1);
    const double bound = gemm1 > 0 ? counter(ucb, "GFLOP_per_decision") / gemm1 : 0;
    std::printf(
        "UCB decision (humanoid dims, L 12, N 64, 1 thread): %.0f us (p99 %.0f us); FLOP-bound "
        "time at the 1-thread oneDNN f32 GEMM rate %.0f us; ratio %.2f\n",
        ucb->realSeconds * 1e6, counter(ucb, "p99_us"), bound * 1e6,
        bound > 0 ? ucb->realSeconds / bound : 0.0);
    if (const auto* loaded = reporter.find("BM_UcbDecision/1")) {
      std::printf(
          "UCB decision with a learner updating on %.0f thread(s) in another process: %.0f us "
          "(p99 %.0f us, max %.0f us), %.2fx the idle latency\n",
          counter(loaded, "load_threads"), loaded->realSeconds * 1e6, counter(loaded, "p99_us"),
          counter(loaded, "max_us"),
          ucb->realSeconds > 0 ? loaded->realSeconds / ucb->realSeconds : 0);
    }
  }
  for (const auto& kv : reporter.results) {
    if (kv.first.rfind("BM_EnvStep/", 0) != 0) continue;
    std::string task = kv.first.substr(11);
    task = task.substr(0, task.find('/'));
    if (!kv.second.counters.count("raw_steps_per_s")) {  // another engine's task: no raw twin
      std::printf("env %-16s %9.0f env steps/s\n", task.c_str(),
                  counter(&kv.second, "env_steps_per_s"));
      continue;
    }
    std::printf("env %-16s %9.0f env steps/s, raw mj_step x frame_skip %9.0f/s, overhead %+.1f%%\n",
                task.c_str(), counter(&kv.second, "env_steps_per_s"),
                counter(&kv.second, "raw_steps_per_s"), 100 * counter(&kv.second, "overhead"));
  }
  benchmark::Shutdown();
  return 0;
}
