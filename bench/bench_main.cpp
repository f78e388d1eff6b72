// Entry point of e2dc_bench (`make bench`): runs every benchmark, then prints one summary line per
// figure, all from this one run, so ratios compare numbers measured side by side.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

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

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf("\n==== e2dc benchmark summary (one run; ratios are within this run) ====\n");
  const char* dims[] = {"halfcheetah", "humanoid"};
  for (int t = 1; t <= 2; ++t) {
    const auto* gemm = reporter.find("BM_MergeGemm/" + std::to_string(t));
    const double gemmRate = counter(gemm, "GFLOP_per_s");
    if (gemm) std::printf("merge GEMM 16384x256x256, %d thread(s): %.1f GFLOP/s\n", t, gemmRate);
    for (int d = 0; d < 2; ++d) {
      const auto* u =
          reporter.find("BM_LearnerUpdate/" + std::to_string(d) + "/" + std::to_string(t));
      if (!u) continue;
      const double rate = counter(u, "GFLOP_per_s");
      std::printf(
          "update %-11s %d thread(s): %.2f updates/s, %.1f GFLOP/update, %.1f GFLOP/s, "
          "%.0f%% of the same-run GEMM rate\n",
          dims[d], t, counter(u, "updates_per_s"), counter(u, "GFLOP_per_update"), rate,
          gemmRate > 0 ? 100 * rate / gemmRate : 0.0);
    }
  }
  if (const auto* ucb = reporter.find("BM_UcbDecision")) {
    const double gemm1 = counter(reporter.find("BM_MergeGemm/1"), "GFLOP_per_s");
    const double bound = gemm1 > 0 ? counter(ucb, "GFLOP_per_decision") / gemm1 : 0;
    std::printf(
        "UCB decision (humanoid dims, L 12, N 64, 1 thread): %.0f us; FLOP-bound time at "
        "the 1-thread GEMM rate %.0f us; ratio %.2f\n",
        ucb->realSeconds * 1e6, bound * 1e6, bound > 0 ? ucb->realSeconds / bound : 0.0);
  }
  for (const auto& kv : reporter.results) {
    if (kv.first.rfind("BM_EnvStep/", 0) != 0) continue;
    std::string task = kv.first.substr(11);
    task = task.substr(0, task.find('/'));
    std::printf("env %-16s %9.0f env steps/s, raw mj_step x frame_skip %9.0f/s, overhead %+.1f%%\n",
                task.c_str(), counter(&kv.second, "env_steps_per_s"),
                counter(&kv.second, "raw_steps_per_s"), 100 * counter(&kv.second, "overhead"));
  }
  benchmark::Shutdown();
  return 0;
}
