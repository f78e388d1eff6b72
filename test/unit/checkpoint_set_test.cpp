// Tests of the checkpoint set's pieces that need no learner: the summary written and read back,
// the checks before a run (temporaries of an interrupted save removed and named, an existing
// checkpoint refused unless resumed or overwritten), and companions rewritten after a resume when
// they do not match the checkpoint. Writing a whole set (writeCheckpointSet) is checkpoint_writer_
// test's, with a real learner and replay buffer.
#include "e2dc/train/checkpoint_set.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "e2dc/rl/weights_file.h"
#include "e2dc/util/container_file.h"
#include "temp_folder.h"

namespace e2dc {
namespace train {
namespace {

class CheckpointSetTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(folder_.path().empty()); }
  static bool exists(const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
  }
  static CheckpointSummary summaryOf(int64_t updates, const std::string& launch = "") {
    CheckpointSummary s;
    s.variant = "e2dc";
    s.updates = updates;
    s.transitions = 3 * updates;
    s.replaySize = 2 * updates;
    s.refused = 4;
    s.launchId = launch;
    return s;
  }
  static std::vector<char> weightsOf(uint64_t version) {
    rl::WeightSnapshot s;
    s.version = version;
    s.layout = {{"policy/w", 1, 2, 0}};
    s.data = {1.f, 2.f};
    return rl::encodeWeights(s);
  }
  testing::TempFolder folder_{"checkpoint_set_test"};
  const std::string path_ = folder_.path() + "/run.ckpt";
};

TEST_F(CheckpointSetTest, TheSummaryReadsBackWhatWasWritten) {
  std::ofstream(path_ + ".yaml") << checkpointYaml(path_, summaryOf(120, "launch-7"));
  CheckpointSummary back;
  std::string error;
  ASSERT_TRUE(readCheckpointSummary(path_ + ".yaml", &back, &error)) << error;
  EXPECT_EQ(back.variant, "e2dc");
  EXPECT_EQ(back.updates, 120);
  EXPECT_EQ(back.transitions, 360);
  EXPECT_EQ(back.replaySize, 240);
  EXPECT_EQ(back.refused, 4);
  EXPECT_EQ(back.launchId, "launch-7");
  std::ofstream(path_ + ".yaml") << "variant: sac\ntransitions: 5\n";
  EXPECT_FALSE(readCheckpointSummary(path_ + ".yaml", &back, &error));
  EXPECT_EQ(error, "checkpoint summary '" + path_ + ".yaml' has no updates line");
  std::ofstream(path_ + ".yaml") << "updates: many\n";
  EXPECT_FALSE(readCheckpointSummary(path_ + ".yaml", &back, &error));
  EXPECT_NE(error.find("updates"), std::string::npos) << error;
  EXPECT_FALSE(readCheckpointSummary(path_ + ".none", &back, &error));
}

TEST_F(CheckpointSetTest, TemporariesOfAnInterruptedSaveAreRemovedAndNamed) {
  for (const char* tmp : {".tmp", ".weights.tmp", ".yaml.tmp", ".probe.tmp"})
    std::ofstream(path_ + tmp) << "half";
  std::vector<std::string> notes;
  std::string error;
  ASSERT_TRUE(prepareCheckpointPath(path_, false, false, &notes, &error)) << error;
  ASSERT_EQ(notes.size(), 4u);
  for (const char* tmp : {".tmp", ".weights.tmp", ".yaml.tmp", ".probe.tmp"}) {
    EXPECT_FALSE(exists(path_ + tmp)) << tmp;
    EXPECT_NE(
        std::find(notes.begin(), notes.end(),
                  "removed '" + path_ + tmp + "' (4 bytes), a temporary of an interrupted save"),
        notes.end())
        << tmp;
  }
}

TEST_F(CheckpointSetTest, AnExistingCheckpointIsRefusedUnlessResumedOrOverwritten) {
  std::ofstream(path_) << "a checkpoint";
  std::ofstream(path_ + ".yaml") << checkpointYaml(path_, summaryOf(77));
  std::string error;
  EXPECT_FALSE(prepareCheckpointPath(path_, false, false, nullptr, &error));
  EXPECT_EQ(error.rfind("checkpoint '" + path_ + "' already exists (of 77 updates, by " + path_ +
                            ".yaml) and resume is false",
                        0),
            0u)
      << error;
  EXPECT_TRUE(prepareCheckpointPath(path_, true, false, nullptr, &error)) << error;
  EXPECT_TRUE(prepareCheckpointPath(path_, false, true, nullptr, &error)) << error;
  EXPECT_TRUE(exists(path_)) << "overwrite replaces it at the first save, not now";
  EXPECT_FALSE(
      prepareCheckpointPath(folder_.path() + "/no/such/run.ckpt", false, false, nullptr, &error));
  EXPECT_NE(error.find("checkpoint directory '" + folder_.path() + "/no/such' is not writable"),
            std::string::npos)
      << error;
}

TEST_F(CheckpointSetTest, CompanionsThatDoNotMatchTheCheckpointAreRewritten) {
  std::vector<std::string> notes;
  // Missing companions are written.
  reconcileCompanions(path_, weightsOf(50), summaryOf(50), &notes);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[1].rfind("rewrote '" + path_ +
                               ".yaml' from the checkpoint (50 updates); it was "
                               "missing or unreadable",
                           0),
            0u)
      << notes[1];
  rl::WeightSnapshot snap;
  std::string error;
  ASSERT_TRUE(rl::loadWeightsFile(path_ + ".weights", &snap, &error)) << error;
  EXPECT_EQ(snap.version, 50u);
  // A matching set is left alone.
  notes.clear();
  reconcileCompanions(path_, weightsOf(50), summaryOf(50), &notes);
  EXPECT_TRUE(notes.empty());
  // Companions ahead of the checkpoint (a cut between the renames) are brought back to it.
  std::vector<char> ahead = weightsOf(90);
  ASSERT_TRUE(writeFileAtomically(path_ + ".weights", ahead, &error)) << error;
  std::ofstream(path_ + ".yaml") << checkpointYaml(path_, summaryOf(90));
  reconcileCompanions(path_, weightsOf(50), summaryOf(50), &notes);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0], "rewrote '" + path_ +
                          ".weights' from the checkpoint (50 updates); it was of 90 updates");
  EXPECT_EQ(notes[1],
            "rewrote '" + path_ + ".yaml' from the checkpoint (50 updates); it was of 90 updates");
  CheckpointSummary back;
  ASSERT_TRUE(readCheckpointSummary(path_ + ".yaml", &back, &error)) << error;
  EXPECT_EQ(back.updates, 50);
}

}  // namespace
}  // namespace train
}  // namespace e2dc
