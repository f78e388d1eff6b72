// Tests of the default checkpoint per run: names, the newest run of a task/variant/seed, a
// respawned learner finding its own launch's checkpoint (and only that), and pruning old runs.
#include "e2dc/train/run_checkpoints.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "e2dc/train/checkpoint_set.h"
#include "temp_folder.h"

namespace e2dc {
namespace train {
namespace {

constexpr std::time_t kStart = 1700000000;  // 2023-11-14 22:13:20 UTC

class RunCheckpoints : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(dir_.empty());
    std::string error;
    ASSERT_TRUE(settingsFrom({{"task", "cartpole"}, {"variant", "e2dc"}, {"seed", "3"}},
                             kLearnerNode, &s_, &error))
        << error;
    s_.loop.checkpoint = kAutoCheckpoint;
  }

  static bool exists(const std::string& p) {
    struct stat st;
    return ::lstat(p.c_str(), &st) == 0;
  }
  // A checkpoint set (the files' contents do not matter here) written by `launch`.
  static void writeSet(const std::string& path, const std::string& launch, bool checkpoint = true) {
    if (checkpoint) std::ofstream(path) << "ckpt";
    std::ofstream(path + ".weights") << "w";
    CheckpointSummary s;
    s.updates = 10;
    s.launchId = launch;
    std::ofstream(path + ".yaml") << checkpointYaml(path, s);
  }
  std::string run(const std::string& when, const std::string& stem = "cartpole-e2dc-seed3") {
    return dir_ + "/" + stem + "-" + when + ".ckpt";
  }
  bool plan(Settings* s, CheckpointPlan* p, std::string* error, std::time_t now = kStart) {
    return planCheckpointIn(dir_, now, s, p, error);
  }

  testing::TempFolder folder_{"runs_test"};
  const std::string dir_ = folder_.path();
  Settings s_;
};

TEST_F(RunCheckpoints, NamesCarryTaskVariantSeedAndTheStartTime) {
  EXPECT_EQ(runStem("cartpole", "iqn_mtv", 12), "cartpole-iqn_mtv-seed12");
  EXPECT_EQ(runStem("my robot/v-2", "e2dc", 0), "my_robot_v_2-e2dc-seed0");
  const std::string stem = "cartpole-e2dc-seed3";
  const std::string first = newRunPath(dir_, stem, kStart);
  EXPECT_EQ(first, run("20231114-221320"));
  // A second run in the same second, and a third: never a taken name.
  writeSet(first, "a", /*checkpoint=*/false);
  const std::string second = newRunPath(dir_, stem, kStart);
  EXPECT_EQ(second, run("20231114-221320-2"));
  std::ofstream(second + ".tmp") << "x";
  EXPECT_EQ(newRunPath(dir_, stem, kStart), run("20231114-221320-3"));
}

TEST_F(RunCheckpoints, ListsOnlyThisStemsCompleteRunsNewestFirst) {
  writeSet(run("20240101-000000"), "a");
  writeSet(run("20240301-000000"), "b");
  writeSet(run("20240301-000000-2"), "c");
  writeSet(run("20240501-000000"), "d", /*checkpoint=*/false);  // never saved whole
  writeSet(run("20250101-000000", "cartpole-e2dc-seed30"), "e");
  writeSet(run("20250101-000000", "cartpole-iqn-seed3"), "f");
  std::ofstream(dir_ + "/cartpole-e2dc-seed3-notatime.ckpt") << "x";
  std::ofstream(dir_ + "/cartpole-e2dc-seed3-20240101-000000.ckpt.bak") << "x";
  const std::vector<RunCheckpoint> runs = listRuns(dir_, "cartpole-e2dc-seed3");
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].path, run("20240301-000000-2"));
  EXPECT_EQ(runs[0].serial, 2);
  EXPECT_EQ(runs[1].path, run("20240301-000000"));
  EXPECT_EQ(runs[2].path, run("20240101-000000"));
  EXPECT_EQ(runs[2].started, "20240101-000000");
  EXPECT_EQ(listRuns(dir_, "cartpole-e2dc-seed3", /*complete=*/false).size(), 4u);
  EXPECT_TRUE(listRuns(dir_ + "/missing", "cartpole-e2dc-seed3").empty());
}

TEST_F(RunCheckpoints, AFreshLaunchStartsANewRunAndNeverTakesAnother) {
  writeSet(run("20240101-000000"), "an earlier launch");
  s_.loop.launchId = "this launch";
  CheckpointPlan p;
  std::string error;
  ASSERT_TRUE(plan(&s_, &p, &error)) << error;
  EXPECT_EQ(p.path, run("20231114-221320"));
  EXPECT_FALSE(p.resume);
  EXPECT_FALSE(p.respawn);
  EXPECT_TRUE(p.automatic);
  EXPECT_EQ(s_.loop.checkpoint, p.path);
  EXPECT_FALSE(s_.loop.resume);
  EXPECT_EQ(p.stem, "cartpole-e2dc-seed3");
  EXPECT_EQ(p.folder, dir_);
}

TEST_F(RunCheckpoints, ARespawnedLearnerResumesItsOwnLaunchsNewestRun) {
  writeSet(run("20240101-000000"), "L");
  writeSet(run("20240201-000000"), "L");
  writeSet(run("20240301-000000"), "another");                  // newer, but not ours
  writeSet(run("20240401-000000"), "L", /*checkpoint=*/false);  // ours, never complete
  s_.loop.launchId = "L";
  CheckpointPlan p;
  std::string error;
  ASSERT_TRUE(plan(&s_, &p, &error)) << error;
  EXPECT_EQ(p.path, run("20240201-000000"));
  EXPECT_TRUE(p.resume);
  EXPECT_TRUE(p.respawn);
  EXPECT_TRUE(s_.loop.resume);
  ASSERT_EQ(p.notes.size(), 1u);
  EXPECT_NE(p.notes[0].find("started again"), std::string::npos) << p.notes[0];
  // Without a launch id nothing is anyone's: a new run.
  Settings bare = s_;
  bare.loop.checkpoint = kAutoCheckpoint;
  bare.loop.resume = false;
  bare.loop.launchId.clear();
  ASSERT_TRUE(plan(&bare, &p, &error)) << error;
  EXPECT_FALSE(p.resume);
}

TEST_F(RunCheckpoints, ResumeWithAutoTakesTheNewestRun) {
  s_.loop.resume = true;
  CheckpointPlan p;
  std::string error;
  EXPECT_FALSE(plan(&s_, &p, &error));
  EXPECT_NE(error.find("no checkpoint of cartpole-e2dc-seed3"), std::string::npos) << error;
  EXPECT_NE(error.find(dir_), std::string::npos) << error;
  writeSet(run("20240101-000000"), "a");
  writeSet(run("20240301-000000"), "b");
  s_.loop.checkpoint = kAutoCheckpoint;
  ASSERT_TRUE(plan(&s_, &p, &error)) << error;
  EXPECT_EQ(p.path, run("20240301-000000"));
  EXPECT_TRUE(p.resume);
  EXPECT_FALSE(p.respawn);
}

TEST_F(RunCheckpoints, AGivenPathIsUsedAsItIsUnlessThisLaunchWroteIt) {
  const std::string path = dir_ + "/mine.ckpt";
  s_.loop.checkpoint = path;
  s_.loop.launchId = "L";
  CheckpointPlan p;
  std::string error;
  ASSERT_TRUE(plan(&s_, &p, &error)) << error;
  EXPECT_EQ(p.path, path);
  EXPECT_FALSE(p.resume);
  EXPECT_FALSE(p.automatic);
  writeSet(path, "another");  // another run's: resume stays false (the loop then refuses it)
  ASSERT_TRUE(plan(&s_, &p, &error)) << error;
  EXPECT_FALSE(p.resume);
  writeSet(path, "L");  // this launch's own: resumed
  ASSERT_TRUE(plan(&s_, &p, &error)) << error;
  EXPECT_TRUE(p.resume);
  EXPECT_TRUE(p.respawn);
  EXPECT_EQ(s_.loop.checkpoint, path);
  s_.loop.checkpoint.clear();  // none stays none
  s_.loop.resume = false;
  ASSERT_TRUE(plan(&s_, &p, &error)) << error;
  EXPECT_EQ(p.path, "");
  EXPECT_FALSE(p.resume);
}

TEST_F(RunCheckpoints, PruningKeepsTheNewestRunsAndTheCurrentOne) {
  const std::vector<std::string> when = {"20240101-000000", "20240201-000000", "20240301-000000",
                                         "20240401-000000", "20240501-000000"};
  for (const std::string& w : when) writeSet(run(w), "x");
  std::ofstream(run(when[0]) + ".tmp") << "x";  // an interrupted save's temporary goes too
  std::remove(run(when[1]).c_str());  // a run whose checkpoint is gone: its companions go too
  std::ofstream(dir_ + "/unrelated.ckpt") << "x";
  writeSet(run("20200101-000000", "cartpole-iqn-seed3"), "x");
  std::vector<std::string> removed;
  std::string error;
  ASSERT_TRUE(pruneRuns(dir_, "cartpole-e2dc-seed3", 2, run(when[0]), &removed, &error)) << error;
  EXPECT_TRUE(exists(run(when[4])));
  EXPECT_TRUE(exists(run(when[3])));
  EXPECT_TRUE(exists(run(when[0])));  // the current run, although old
  EXPECT_TRUE(exists(run(when[0]) + ".tmp"));
  for (const std::string& w : {when[1], when[2]})
    for (const char* ext : {"", ".weights", ".yaml"})
      EXPECT_FALSE(exists(run(w) + ext)) << w << ext;
  EXPECT_EQ(removed.size(), 5u);  // when[1] had no checkpoint file
  EXPECT_TRUE(exists(dir_ + "/unrelated.ckpt"));
  EXPECT_TRUE(exists(run("20200101-000000", "cartpole-iqn-seed3")));
  removed.clear();
  ASSERT_TRUE(pruneRuns(dir_, "cartpole-e2dc-seed3", 0, "", &removed, &error));
  EXPECT_TRUE(removed.empty()) << "keep 0 keeps all";
}

}  // namespace
}  // namespace train
}  // namespace e2dc
