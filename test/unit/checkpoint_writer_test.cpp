// Tests of the checkpoint writer alone, on a small learner and replay buffer: a blocking write
// and a background one give the same files; while a background write runs the buffer is frozen
// and new transitions wait on the side list, which joins the ring when it completes (also early,
// when the side list is full); what is counted (written updates, failures, seconds); and every
// refusal with its message.
#include "e2dc/train/checkpoint_writer.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/util/threads.h"

namespace e2dc {
namespace train {
namespace {

rl::LearnerConfig config() {
  rl::LearnerConfig c;
  c.obsDim = 4;
  c.actDim = 1;
  c.hidden = 8;
  c.embedDim = 4;
  c.batchSize = 4;
  c.numQuantiles = 4;
  c.targetQuantiles = 2;
  c.targetActions = 2;
  c.threads = 1;
  return c;
}

void add(rl::ReplayBuffer* replay, int k) {
  const float v = 0.01f * static_cast<float>(k);
  const float obs[4] = {v, -v, 0.5f, 1}, act[1] = {v}, next[4] = {-v, v, 0, 1};
  std::string error;
  ASSERT_TRUE(replay->add(obs, 4, act, 1, static_cast<float>(k), next, 4, false, &error)) << error;
}

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

class CheckpointWriterTest : public ::testing::Test {
 protected:
  CheckpointWriterTest() : learner_((setThreads(1), config())), replay_(4, 1, 100) {}
  void SetUp() override {
    std::string templ = ::testing::TempDir() + "/e2dc_writer_XXXXXX";
    ASSERT_TRUE(mkdtemp(&templ[0])) << templ;
    dir_ = templ;
    for (int k = 0; k < 20; ++k) add(&replay_, k);
    replay_.reserveBatch(4);
    Rng rng(3);
    rl::Batch<float> batch;
    for (int u = 0; u < 3; ++u) {
      replay_.sample(4, rng, &batch);
      learner_.update(batch);
    }
  }
  void TearDown() override { ASSERT_EQ(std::system(("rm -rf '" + dir_ + "'").c_str()), 0); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  CheckpointSummary summary() const {
    CheckpointSummary s;
    s.variant = "e2dc";
    s.updates = learner_.updates();
    s.transitions = replay_.added();
    s.replaySize = replay_.size();
    return s;
  }
  std::string dir_;
  rl::Learner<float> learner_;
  rl::ReplayBuffer replay_;
};

TEST_F(CheckpointWriterTest, ABackgroundWriteIsTheBlockingOneWhileTransitionsArrive) {
  const std::vector<char> block{'l', 'o', 'o', 'p'};
  CheckpointWriter blocking(path("a.ckpt"), &replay_, 50);
  std::string error;
  ASSERT_TRUE(blocking.write(learner_, block, summary(), &error)) << error;
  EXPECT_EQ(blocking.writtenUpdates(), 3);
  EXPECT_GT(blocking.lastSeconds(), 0.0);
  EXPECT_FALSE(blocking.pending());

  CheckpointWriter background(path("b.ckpt"), &replay_, 50);
  ASSERT_TRUE(background.start(learner_, block, summary(), &error)) << error;
  EXPECT_TRUE(background.pending());
  EXPECT_TRUE(replay_.frozen());
  for (int k = 20; k < 30; ++k) add(&replay_, k);  // on the side list meanwhile
  EXPECT_EQ(replay_.size(), 20);
  EXPECT_EQ(replay_.added(), 30);
  EXPECT_TRUE(background.finish(&error)) << error;
  EXPECT_FALSE(background.pending());
  EXPECT_FALSE(background.busy());
  EXPECT_FALSE(replay_.frozen());
  EXPECT_EQ(replay_.size(), 30) << "the side list joined the ring";
  EXPECT_EQ(background.writtenUpdates(), 3);
  EXPECT_EQ(background.failures(), 0);
  for (const char* ext : {"", ".weights"})
    EXPECT_EQ(slurp(path("a.ckpt") + ext), slurp(path("b.ckpt") + ext)) << ext;

  // What was written is the state captured: the 20 transitions of then, and the block.
  rl::Learner<float> again(config());
  rl::ReplayBuffer read(4, 1, 100);
  std::vector<char> extra;
  ASSERT_TRUE(rl::loadCheckpoint(path("b.ckpt"), &again, &read, &extra, &error)) << error;
  EXPECT_EQ(again.updates(), 3);
  EXPECT_EQ(read.size(), 20);
  EXPECT_EQ(extra, block);
}

TEST_F(CheckpointWriterTest, AFullSideListCompletesTheWriteEarly) {
  CheckpointWriter w(path("c.ckpt"), &replay_, 2);
  std::string error;
  ASSERT_TRUE(w.start(learner_, {}, summary(), &error)) << error;
  add(&replay_, 20);
  add(&replay_, 21);
  EXPECT_TRUE(replay_.sideFull());
  w.complete();  // what the loop does before its next add
  EXPECT_FALSE(replay_.frozen());
  EXPECT_FALSE(w.busy());
  EXPECT_TRUE(w.pending()) << "finish() still reports the outcome";
  add(&replay_, 22);
  EXPECT_EQ(replay_.size(), 23);
  EXPECT_TRUE(w.finish(&error)) << error;
  EXPECT_EQ(w.writtenUpdates(), 3);
}

TEST_F(CheckpointWriterTest, RefusalsSayWhy) {
  std::string error;
  CheckpointWriter none("", &replay_, 10);
  EXPECT_FALSE(none.write(learner_, {}, summary(), &error));
  EXPECT_EQ(error, "no checkpoint path is set");
  EXPECT_FALSE(none.start(learner_, {}, summary(), &error));
  EXPECT_EQ(error, "no checkpoint path is set");
  EXPECT_FALSE(none.finish(&error));
  EXPECT_EQ(error, "no checkpoint is being written");
  EXPECT_EQ(none.failures(), 0) << "a refusal is no failed write";

  CheckpointWriter w(path("d.ckpt"), &replay_, 10);
  ASSERT_TRUE(w.start(learner_, {}, summary(), &error)) << error;
  EXPECT_FALSE(w.start(learner_, {}, summary(), &error));
  EXPECT_TRUE(has(error, "'" + path("d.ckpt") + "' is being written already")) << error;
  EXPECT_TRUE(w.finish(&error)) << error;
  EXPECT_FALSE(w.finish(&error));
  EXPECT_EQ(error, "no checkpoint is being written");
}

TEST_F(CheckpointWriterTest, FailedWritesAreCountedAndNameTheFile) {
  const std::string missing = path("gone/e.ckpt");
  CheckpointWriter w(missing, &replay_, 10);
  std::string error;
  EXPECT_FALSE(w.write(learner_, {}, summary(), &error));
  EXPECT_TRUE(has(error, missing) && has(error, "No such file")) << error;
  EXPECT_EQ(w.failures(), 1);
  ASSERT_TRUE(w.start(learner_, {}, summary(), &error)) << error;
  EXPECT_FALSE(w.finish(&error));
  EXPECT_TRUE(has(error, missing)) << error;
  EXPECT_EQ(w.failures(), 2);
  EXPECT_EQ(w.writtenUpdates(), 0);
  EXPECT_FALSE(replay_.frozen());
}

// A blocking write with a background one pending completes that one first (its outcome counted).
TEST_F(CheckpointWriterTest, ABlockingWriteCompletesThePendingOne) {
  CheckpointWriter w(path("f.ckpt"), &replay_, 10);
  std::string error;
  ASSERT_TRUE(w.start(learner_, {}, summary(), &error)) << error;
  rl::Batch<float> batch;
  Rng rng(4);
  replay_.sample(4, rng, &batch);
  learner_.update(batch);  // updates go on while it runs
  ASSERT_TRUE(w.write(learner_, {}, summary(), &error)) << error;
  EXPECT_FALSE(w.pending());
  EXPECT_EQ(w.writtenUpdates(), 4);
  EXPECT_EQ(w.failures(), 0);
}

TEST_F(CheckpointWriterTest, TheDestructorWaitsForTheWrite) {
  {
    CheckpointWriter w(path("g.ckpt"), &replay_, 10);
    std::string error;
    ASSERT_TRUE(w.start(learner_, {}, summary(), &error)) << error;
  }
  struct stat st;
  EXPECT_EQ(::stat(path("g.ckpt").c_str(), &st), 0) << "the write was cut off";
  EXPECT_FALSE(replay_.frozen());
}

TEST(CheckpointWriter, TheSideListHoldsSixtyFourMegabytesAtMostTheCapacity) {
  const int64_t per = 4 * (2 * 11 + 3 + 2);  // hopper: obs 11, act 3
  EXPECT_EQ(CheckpointWriter::sideCapacityFor(11, 3, 1000000),
            CheckpointWriter::kSideListBytes / per);
  EXPECT_EQ(CheckpointWriter::sideCapacityFor(11, 3, 1000), 1000);
  EXPECT_EQ(CheckpointWriter::sideCapacityFor(1 << 30, 1, 1000), 1);  // no int overflow
}

}  // namespace
}  // namespace train
}  // namespace e2dc
