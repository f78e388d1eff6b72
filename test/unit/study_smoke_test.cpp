// scripts/study.py with a tiny budget: variants x seeds on the cart-pole plus an extra arm, run two
// at a time through the built e2dc_train; curves, the results table and the distribution-matching
// table come out; a second call skips finished runs and a run whose completion mark is gone
// resumes from its checkpoint.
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
    out_ = fs::temp_directory_path() / ("e2dc_study_smoke_" + std::to_string(getpid()));
    fs::remove_all(out_);
    const std::string bin = binDir();
    cmd_ = std::string("/usr/bin/python3 ") + E2DC_SOURCE_DIR + "/scripts/study.py --out " +
           out_.string() + " --train " + bin + "/e2dc_train --dist-match " + bin +
           "/e2dc_dist_match --tasks cartpole --variants sac,e2dc --seeds 0,1 --steps 600"
           " --set warmup_steps=300,eval_every=300,eval_episodes=1,hidden=8,batch_size=16"
           " --set-for e2dc:embed_dim=4,num_quantiles=4,summary_quantiles=4,target_quantiles=2,"
           "target_actions=2,ucb_candidates=3,ucb_lambda=1"
           " --extra sampled:e2dc:cartpole:ucb_fractions=sampled --rollouts 8 --jobs 2";
  }
  void TearDown() override { fs::remove_all(out_); }
  fs::path out_;
  std::string cmd_;
};

TEST_F(StudySmoke, RunsReportsSkipsAndResumes) {
  Result r = run(cmd_);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* arm : {"sac", "e2dc", "e2dc-sampled"}) {
    for (int seed : {0, 1}) {
      const fs::path base = out_ / "runs" / "cartpole" / arm / ("seed" + std::to_string(seed));
      for (const char* ext : {".csv", ".ckpt", ".done", ".log"})
        EXPECT_TRUE(fs::exists(base.string() + ext)) << base << ext;
      // Evaluations at 300 and 600 steps.
      const std::string csv = slurp(base.string() + ".csv");
      EXPECT_TRUE(has(csv, "\n300,") && has(csv, "\n600,")) << arm << " " << seed << ":\n" << csv;
    }
  }
  EXPECT_GT(fs::file_size(out_ / "curves_cartpole.png"), 1000u);
  const std::string table = slurp(out_ / "results.md");
  EXPECT_TRUE(has(table, "| task | sac | e2dc | e2dc-sampled |")) << table;
  EXPECT_TRUE(has(table, "| cartpole | ")) << table;
  EXPECT_TRUE(has(table, "0.6 K steps, 2 seeds")) << table;
  // Distribution matching for the runs with a quantile critic (not sac's scalar one).
  EXPECT_TRUE(has(table, "| cartpole | e2dc seed 0 |")) << table;
  EXPECT_TRUE(has(table, "| cartpole | e2dc-sampled seed 1 |")) << table;
  EXPECT_FALSE(has(table, "| cartpole | sac seed")) << table;
  EXPECT_TRUE(fs::exists(out_ / "w1_cartpole_e2dc_seed0.png"));

  // Again: nothing left to do.
  r = run(cmd_);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole e2dc seed 0: skip (done)")) << r.output;
  EXPECT_FALSE(has(r.output, ": start")) << r.output;

  // A run without its completion mark resumes from its checkpoint.
  fs::remove(out_ / "runs" / "cartpole" / "sac" / "seed1.done");
  r = run(cmd_);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r.output, "cartpole sac seed 1: start (resume)")) << r.output;
  EXPECT_TRUE(has(slurp(out_ / "runs" / "cartpole" / "sac" / "seed1.log"), "--resume true"));
}

TEST_F(StudySmoke, AFailingRunIsReportedAndTheStudyFails) {
  const Result r = run(cmd_ + " --set no_such_key=1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(has(r.output, "FAILED (exit 2")) << r.output;
}

}  // namespace
