// scripts/study.py with a tiny budget: variants x seeds on the cart-pole plus an extra arm, run two
// at a time through the built e2dc_train in a fresh work folder; the report (interval tables,
// curves, profiles, distribution matching over two start states) comes out; a second call skips
// finished runs, a run whose completion mark is gone resumes, and a run whose marker names another
// setting or commit is redone.
#include <gtest/gtest.h>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_command.h"

namespace {

namespace fs = std::filesystem;

std::string binDir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  return fs::path(buf).parent_path().string();
}

using Result = e2dc::testing::CommandResult;

Result run(const std::string& cmd) {
  return e2dc::testing::runCommand(cmd);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool has(const std::string& text, const std::string& part) {
  return e2dc::testing::contains(text, part);
}

class StudySmoke : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("e2dc_study_smoke_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    out_ = dir_ / "out";
    work_ = dir_ / "work";
    const std::string bin = binDir();
    cmd_ = std::string("/usr/bin/python3 ") + E2DC_SOURCE_DIR + "/scripts/study.py --out " +
           out_.string() + " --work " + work_.string() + " --train " + bin +
           "/e2dc_train --dist-match " + bin +
           "/e2dc_dist_match --tasks cartpole --variants sac,e2dc --seeds 0,1 --steps 600"
           " --set warmup_steps=300,eval_every=300,eval_episodes=1,hidden=8,batch_size=16"
           " --set-for e2dc:embed_dim=4,num_quantiles=4,summary_quantiles=4,target_quantiles=2,"
           "target_actions=2,ucb_candidates=3"
           " --extra sampled:e2dc:cartpole:ucb_fractions=sampled --rollouts 8 --w1-starts 2"
           " --w1-task cartpole --compare e2dc:sac --reference cartpole=1000"
           " --bootstrap-reps 100 --jobs 2";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path runPath(const char* arm, int seed) const {
    return work_ / "runs" / "cartpole" / arm / ("seed" + std::to_string(seed));
  }
  fs::path dir_, out_, work_;
  std::string cmd_;
};

TEST_F(StudySmoke, RunsReportsSkipsAndResumes) {
  Result r = run(cmd_ + " --set-for sac:policy_lr=0.0003");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(has(r.output, "skip")) << r.output;
  for (const char* arm : {"sac", "e2dc", "e2dc-sampled"}) {
    for (int seed : {0, 1}) {
      const fs::path base = runPath(arm, seed);
      for (const char* ext : {".csv", ".ckpt", ".done", ".started", ".log"})
        EXPECT_TRUE(fs::exists(base.string() + ext)) << base << ext;
      // Evaluations at 300 and 600 steps.
      const std::string csv = slurp(base.string() + ".csv");
      EXPECT_TRUE(has(csv, "\n300,") && has(csv, "\n600,")) << arm << " " << seed << ":\n" << csv;
      // The report holds the per-run CSVs, nothing else of the runs.
      EXPECT_EQ(slurp(out_ / "runs" / "cartpole" / arm / ("seed" + std::to_string(seed) + ".csv")),
                csv);
      EXPECT_FALSE(fs::exists(out_ / "runs" / "cartpole" / arm / "seed0.ckpt"));
    }
  }
  // The marker names the binary's commit and build and every resolved setting.
  const std::string done = slurp(runPath("e2dc", 0).string() + ".done");
  EXPECT_TRUE(has(done, "\"commit\": \"")) << done;
  EXPECT_TRUE(has(done, "\"compiler\": \"")) << done;
  EXPECT_TRUE(has(done, "\"ucb_candidates\": \"3\"")) << done;
  EXPECT_TRUE(has(done, "\"gamma\": \"0.99\"")) << done;
  EXPECT_TRUE(has(done, "\"fingerprint\": \"")) << done;

  EXPECT_GT(fs::file_size(out_ / "curves_cartpole.png"), 1000u);
  EXPECT_GT(fs::file_size(out_ / "profile.png"), 1000u);
  const std::string table = slurp(out_ / "report.md");
  EXPECT_TRUE(has(table, "| arm | runs | IQM [95% CI] |")) << table;
  EXPECT_TRUE(has(table, "| e2dc-sampled | 2 | ")) << table;
  EXPECT_TRUE(has(table, "| e2dc | sac | cartpole | ")) << table;
  EXPECT_TRUE(has(table, "normalised IQM")) << table;
  // Distribution matching for the arms with a quantile critic (not sac's scalar one), two start
  // states each.
  const std::string w1 = slurp(out_ / "w1.csv");
  EXPECT_TRUE(has(w1, "cartpole,e2dc,0,1,")) << w1;
  EXPECT_TRUE(has(w1, "cartpole,e2dc-sampled,1,0,")) << w1;
  EXPECT_FALSE(has(w1, ",sac,")) << w1;

  // Again: nothing left to do.
  r = run(cmd_ + " --set-for sac:policy_lr=0.0003");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole e2dc seed 0: skip (done)")) << r.output;
  EXPECT_FALSE(has(r.output, ": start")) << r.output;

  // A run without its completion mark resumes from its checkpoint.
  fs::remove(runPath("sac", 1).string() + ".done");
  r = run(cmd_ + " --set-for sac:policy_lr=0.0003");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole sac seed 1: start (resume)")) << r.output;
  EXPECT_TRUE(has(slurp(runPath("sac", 1).string() + ".log"), "--resume true"));

  // A changed setting redoes the runs it touches, from scratch, and only those; a redone run's
  // distribution matching is computed again.
  EXPECT_TRUE(fs::exists(runPath("e2dc", 0).string() + ".w1_start0_r8.txt"));
  std::ofstream(runPath("sac", 0).string() + ".w1_start0_r8.txt") << "of the old checkpoint\n";
  r = run(cmd_ + " --set-for sac:policy_lr=0.001");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole sac seed 0: redo: policy_lr 0.0003 -> 0.001")) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole sac seed 1: redo: policy_lr 0.0003 -> 0.001")) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole e2dc seed 0: skip (done)")) << r.output;
  EXPECT_FALSE(has(slurp(runPath("sac", 1).string() + ".log"), "--resume true"));
  EXPECT_TRUE(has(slurp(runPath("sac", 1).string() + ".done"), "\"policy_lr\": \"0.001\""));
  EXPECT_FALSE(fs::exists(runPath("sac", 0).string() + ".w1_start0_r8.txt"));
  EXPECT_TRUE(fs::exists(runPath("e2dc", 0).string() + ".w1_start0_r8.txt"));

  // A marker of another commit is redone too; --keep-stale keeps it and the report says so.
  const fs::path marker = runPath("sac", 0).string() + ".done";
  std::string text = slurp(marker);
  const size_t at = text.find("\"commit\": \"") + 11;
  text.replace(at, 7, "0000000");
  std::ofstream(marker) << text;
  r = run(cmd_ + " --set-for sac:policy_lr=0.001 --keep-stale");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole sac seed 0: kept stale (--keep-stale): commit 0000000"))
      << r.output;
  EXPECT_TRUE(has(slurp(out_ / "report.md"), "**Stale runs kept**")) << slurp(out_ / "report.md");
  r = run(cmd_ + " --set-for sac:policy_lr=0.001");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole sac seed 0: redo: commit 0000000")) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole sac seed 0: start")) << r.output;
}

std::string section(const std::string& report, const std::string& from, const std::string& to) {
  const size_t a = report.find(from);
  const size_t b = report.find(to, a == std::string::npos ? 0 : a);
  if (a == std::string::npos || b == std::string::npos) return "(no '" + from + "' section)";
  return report.substr(a, b - a);
}

// --order seed runs every arm of a seed before the next seed; --commit-runs commits each finished
// run's CSV and marker to the checkout that holds the report; --from-runs rebuilds the report's
// tables from those CSVs alone.
TEST_F(StudySmoke, CommitsEachFinishedRunAndRecomputesFromItsCsvs) {
  const fs::path repo = dir_ / "repo";
  fs::create_directories(repo);
  const std::string git = "git -C " + repo.string() + " ";
  ASSERT_EQ(run(git + "init -q && " + git + "config user.name study && " + git +
                "config user.email study@localhost && " + git + "commit -q --allow-empty -m start")
                .status,
            0);
  const fs::path out = repo / "report";
  Result r = run(cmd_ + " --out " + out.string() + " --jobs 1 --order seed --commit-runs");
  ASSERT_EQ(r.status, 0) << r.output;
  const size_t lastSeed0 = r.output.rfind("seed 0: start");
  const size_t firstSeed1 = r.output.find("seed 1: start");
  EXPECT_TRUE(lastSeed0 != std::string::npos && firstSeed1 != std::string::npos &&
              lastSeed0 < firstSeed1)
      << r.output;
  const Result log = run(git + "log --format=%s");
  EXPECT_TRUE(has(log.output, "study: cartpole e2dc-sampled seed 1 finished (built from "))
      << log.output;
  const Result files = run(git + "ls-files");
  for (const char* arm : {"sac", "e2dc", "e2dc-sampled"})
    for (const char* ext : {".csv", ".json"}) {
      const std::string path = std::string("report/runs/cartpole/") + arm + "/seed1" + ext;
      EXPECT_TRUE(has(files.output, path)) << path << "\n" << files.output;
    }
  EXPECT_EQ(run(git + "status --porcelain report/runs").output, "");
  EXPECT_EQ(slurp(out / "runs" / "cartpole" / "e2dc" / "seed0.csv"),
            slurp(runPath("e2dc", 0).string() + ".csv"));
  EXPECT_TRUE(has(slurp(out / "runs" / "cartpole" / "e2dc" / "seed0.json"), "\"commit\": \""));

  const fs::path again = dir_ / "again";
  r = run(cmd_ + " --out " + again.string() + " --from-runs " + (out / "runs").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string first = slurp(out / "report.md"), second = slurp(again / "report.md");
  EXPECT_TRUE(has(second, "Recomputed by `scripts/study.py --from-runs")) << second;
  EXPECT_TRUE(has(second, "The runs' markers beside them name the binary's commit")) << second;
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"## Final returns per task", "## Across tasks"},
        {"## Across tasks", "## Probability of improvement"},
        {"## Probability of improvement", "Learning curves"},
        {"## Distribution matching", "Per start state"}}) {
    EXPECT_EQ(section(second, from, to), section(first, from, to)) << from;
    EXPECT_FALSE(has(section(first, from, to), "(no '")) << from << "\n" << first;
  }
}

TEST_F(StudySmoke, AFailingRunIsReportedAndTheStudyFails) {
  const Result r = run(cmd_ + " --set no_such_key=1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(has(r.output, "FAILED")) << r.output;
  EXPECT_TRUE(has(r.output, "no_such_key")) << r.output;
}

TEST_F(StudySmoke, MissingRunsAreNamedInTheReport) {
  Result r = run(cmd_ + " --report-only");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(slurp(out_ / "report.md"), "**Missing runs**")) << slurp(out_ / "report.md");
  EXPECT_TRUE(has(slurp(out_ / "report.md"), "cartpole e2dc seed 1")) << slurp(out_ / "report.md");
}

// Both protocols resolve every run's settings with this build (no run is started).
TEST(StudyProtocols, EveryRunResolves) {
  const std::string bin = binDir();
  const fs::path dir = fs::temp_directory_path() / ("e2dc_protocols_" + std::to_string(getpid()));
  for (const char* script : {"run_study.sh", "run_paper_study.sh"}) {
    fs::remove_all(dir);
    const Result r = run("STUDY_WORK=" + dir.string() + " STUDY_OUT=" + dir.string() +
                         "/out bash " + E2DC_SOURCE_DIR + "/scripts/" + script +
                         " --report-only --no-dist-match --train " + bin + "/e2dc_train");
    EXPECT_EQ(r.status, 0) << script << ":\n" << r.output;
    EXPECT_FALSE(has(r.output, "FAILED")) << script << ":\n" << r.output;
    const std::string report = slurp(dir / "out" / "report.md");
    EXPECT_TRUE(has(report, "**Missing runs**")) << script << ":\n" << report;
    EXPECT_TRUE(has(report, "| e2dc | ")) << script << ":\n" << report;
  }
  // The Humanoid study, on this checkout's configs and build instead of its pinned tree.
  fs::remove_all(dir);
  {
    const Result r =
        run("STUDY_SOURCE=" + std::string(E2DC_SOURCE_DIR) + " STUDY_HOME=" + dir.string() +
            " STUDY_OUT=" + dir.string() + "/out bash " + E2DC_SOURCE_DIR +
            "/scripts/run_humanoid_study.sh --report-only " + "--no-dist-match --train " + bin +
            "/e2dc_train");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_FALSE(has(r.output, "FAILED")) << r.output;
    const std::string report = slurp(dir / "out" / "report.md");
    for (const char* arm : {"| iqn | humanoid | 0,1,2,3,4 |", "| e2dc | humanoid | 0,1,2,3,4 |",
                            "| sac-w256 | humanoid | 0,1,2,3,4 |", "precision=bfloat16"})
      EXPECT_TRUE(has(report, arm)) << arm << "\n" << report;
  }
  fs::remove_all(dir);
  // The study's protocol: 3 tasks x 3 variants, sac at width 256 on each, two ablations and a
  // bfloat16 arm on hopper, 5 seeds each.
  const Result r = run(std::string("STUDY_WORK=") + dir.string() + " STUDY_OUT=" + dir.string() +
                       "/out bash " + E2DC_SOURCE_DIR + "/scripts/run_study.sh --report-only " +
                       "--no-dist-match --train " + bin + "/e2dc_train");
  const std::string report = slurp(dir / "out" / "report.md");
  for (const char* arm : {"| sac-w256 | hopper, walker2d, halfcheetah | 0,1,2,3,4 |",
                          "| iqn_mtv | hopper | 0,1,2,3,4 |", "| iqn_ucb | hopper | 0,1,2,3,4 |",
                          "| e2dc-bf16 | hopper | 0,1,2,3,4 |"})
    EXPECT_TRUE(has(report, arm)) << arm << "\n" << report;
  fs::remove_all(dir);
}

// The report's numbers come from runs made by this checkout's build, never from files in git.
TEST(StudySources, NoRunsOrMarkersAreCommitted) {
  const Result r = run(std::string("git -C ") + E2DC_SOURCE_DIR +
                       " ls-files docs | grep -E '[.](done|started|ckpt|log)$' || true");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "") << r.output;
}

// The interval estimators against cases with known answers.
TEST(StudyStats, SelfTest) {
  const Result r = run(std::string("/usr/bin/python3 ") + E2DC_SOURCE_DIR +
                       "/scripts/study_stats.py --self-test");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(has(r.output, "FAIL")) << r.output;
  EXPECT_TRUE(has(r.output, "ok  : p(x > y) averages tasks")) << r.output;
}

}  // namespace
