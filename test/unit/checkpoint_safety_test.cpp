// Tests that no run is silently lost and that checkpoints do not stall training: an existing
// checkpoint is not replaced without overwrite, an unwritable directory and stale temporaries are
// dealt with at the start, a failed save is an error naming the file, the companions are renamed
// before the checkpoint and carry its update count (and are repaired on resume), and a checkpoint
// written beside training is byte for byte the blocking one while transitions and updates go on,
// with every transition that arrived meanwhile kept.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "e2dc/rl/checkpoint.h"
#include "e2dc/rl/weights_file.h"
#include "e2dc/train/learner_loop.h"
#include "e2dc/train/trainer.h"
#include "e2dc/util/binary_io.h"
#include "e2dc/util/container_file.h"
#include "e2dc/util/flat_yaml.h"

namespace e2dc {
namespace train {
namespace {

Settings small(const std::string& checkpoint, int64_t capacity = 1000) {
  Settings s;
  std::string error;
  EXPECT_TRUE(settingsFrom({{"variant", "e2dc"},
                            {"task", "cartpole"},
                            {"hidden", "8"},
                            {"embed_dim", "4"},
                            {"batch_size", "4"},
                            {"num_quantiles", "4"},
                            {"target_quantiles", "2"},
                            {"target_actions", "2"},
                            {"threads", "1"},
                            {"warmup_steps", "10"},
                            {"replay_capacity", std::to_string(capacity)},
                            {"checkpoint", checkpoint}},
                           kLearnerNode, &s, &error))
      << error;
  return s;
}

// A fresh directory for one test (under gtest's temporary directory).
class CheckpointSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string templ = ::testing::TempDir() + "/e2dc_ckpt_safety_XXXXXX";
    ASSERT_TRUE(mkdtemp(&templ[0])) << templ;
    dir_ = templ;
  }
  void TearDown() override { ASSERT_EQ(std::system(("rm -rf '" + dir_ + "'").c_str()), 0); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

bool exists(const std::string& p) {
  struct stat st;
  return ::lstat(p.c_str(), &st) == 0;
}

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void spit(const std::string& p, const std::string& text) {
  std::ofstream(p) << text;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// A transition whose values all derive from k, so that any one can be recognised later.
void feed(LearnerLoop* loop, int k, bool update = true) {
  const float v = 0.001f * static_cast<float>(k % 997);
  const std::vector<float> obs{v, -v, 0.5f * v, 1}, act{v}, next{-v, v, 0, 1};
  TransitionView t;
  t.obs = obs.data();
  t.obsSize = obs.size();
  t.action = act.data();
  t.actionSize = act.size();
  t.reward = k;
  t.nextObs = next.data();
  t.nextObsSize = next.size();
  t.terminal = k % 50 == 49;
  std::string error;
  ASSERT_TRUE(loop->add(t, &error)) << error;
  while (update && loop->updateDue()) loop->update();
}

std::unique_ptr<LearnerLoop> make(const Settings& s) {
  std::string error;
  auto l = LearnerLoop::create(s, nullptr, &error);
  EXPECT_TRUE(l) << error;
  return l;
}

long long yamlUpdates(const std::string& p) {
  std::vector<KeyValue> kv;
  std::string error;
  long long u = -1;
  EXPECT_TRUE(readFlatYaml(p, &kv, &error)) << error;
  for (const auto& e : kv) {
    if (e.key == "updates") {
      EXPECT_TRUE(parseInt(e.key, e.value, &u, &error)) << error;
    }
  }
  return u;
}

uint64_t weightsVersion(const std::string& p) {
  rl::WeightSnapshot snap;
  std::string error;
  EXPECT_TRUE(rl::loadWeightsFile(p, &snap, &error)) << error;
  return snap.version;
}

TEST_F(CheckpointSafety, AnExistingCheckpointIsRefusedWithoutOverwrite) {
  const std::string ckpt = path("run.ckpt");
  auto first = make(small(ckpt));
  for (int k = 0; k < 30; ++k) feed(first.get(), k);
  std::string error;
  ASSERT_TRUE(first->saveCheckpoint({}, 0, &error)) << error;
  const std::vector<char> saved = slurp(ckpt);

  // learner_node and e2dc_train both build their loop with LearnerLoop::create.
  EXPECT_FALSE(LearnerLoop::create(small(ckpt), nullptr, &error));
  EXPECT_TRUE(has(error, ckpt) && has(error, "already exists") && has(error, "overwrite")) << error;
  EXPECT_TRUE(has(error, std::to_string(first->learner().updates()) + " updates")) << error;
  TrainerConfig tc = small(ckpt);
  tc.loop.overwrite = false;
  EXPECT_FALSE(Trainer::create(tc, &error));
  EXPECT_TRUE(has(error, "already exists")) << error;

  // With overwrite the run starts, and the old checkpoint stays until the first save.
  Settings again = small(ckpt);
  again.loop.overwrite = true;
  auto second = make(again);
  ASSERT_TRUE(second);
  EXPECT_EQ(slurp(ckpt), saved);
  ASSERT_TRUE(second->saveCheckpoint({}, 0, &error)) << error;
  EXPECT_EQ(yamlUpdates(ckpt + ".yaml"), 0);
  // And resume continues it, of course.
  Settings resume = small(ckpt);
  resume.loop.resume = true;
  EXPECT_TRUE(make(resume));
}

TEST_F(CheckpointSafety, AnUnwritableDirectoryIsReportedAtTheStart) {
  // As root no permission bit stops a write, so make the "directory" a regular file.
  spit(path("file"), "not a directory");
  std::string error;
  EXPECT_FALSE(LearnerLoop::create(small(path("file/run.ckpt")), nullptr, &error));
  EXPECT_TRUE(has(error, "checkpoint directory '" + path("file") + "' is not writable")) << error;
  EXPECT_FALSE(LearnerLoop::create(small(path("missing/run.ckpt")), nullptr, &error));
  EXPECT_TRUE(has(error, "'" + path("missing") + "'") && has(error, "No such file")) << error;
  // The probe leaves nothing behind.
  auto ok = make(small(path("run.ckpt")));
  EXPECT_FALSE(exists(path("run.ckpt.probe.tmp")));
  EXPECT_FALSE(exists(path("run.ckpt")));
}

TEST_F(CheckpointSafety, StaleTemporariesAreRemovedAndNamed) {
  const std::string ckpt = path("run.ckpt");
  for (const char* ext : {".tmp", ".weights.tmp", ".yaml.tmp"}) spit(ckpt + ext, "partial");
  spit(ckpt + ".notes", "someone else's");
  auto loop = make(small(ckpt));
  ASSERT_TRUE(loop);
  for (const char* ext : {".tmp", ".weights.tmp", ".yaml.tmp"}) {
    EXPECT_FALSE(exists(ckpt + ext)) << ext;
    bool named = false;
    for (const std::string& n : loop->startNotes())
      named = named || (has(n, "'" + ckpt + ext + "'") && has(n, "interrupted save"));
    EXPECT_TRUE(named) << ext;
  }
  EXPECT_EQ(loop->startNotes().size(), 3u);
  EXPECT_TRUE(exists(ckpt + ".notes"));
}

TEST_F(CheckpointSafety, AFailedSaveIsAnErrorNamingTheFile) {
  ASSERT_EQ(::mkdir(path("sub").c_str(), 0755), 0);
  const std::string ckpt = path("sub/run.ckpt");
  Settings s = small(ckpt);
  s.loop.checkpointPeriod = 100;
  auto loop = make(s);
  loop->startClock(0);
  for (int k = 0; k < 30; ++k) feed(loop.get(), k);
  ASSERT_EQ(::rmdir(path("sub").c_str()), 0);  // the directory goes away after the start
  std::string error;
  EXPECT_FALSE(loop->saveCheckpoint({}, 0, &error));
  EXPECT_TRUE(has(error, ckpt) && has(error, "No such file")) << error;
  // The same through the background writer.
  feed(loop.get(), 30);
  ASSERT_TRUE(loop->checkpointDue(200));
  error.clear();
  ASSERT_TRUE(loop->startCheckpoint({}, 200, &error)) << error;
  EXPECT_FALSE(loop->checkpointDue(1e9));  // never a second one while one is pending
  EXPECT_FALSE(loop->finishCheckpoint(&error));
  EXPECT_TRUE(has(error, ckpt)) << error;
  EXPECT_EQ(loop->stats().checkpointFailures, 2);
  EXPECT_EQ(loop->stats().checkpointUpdates, 0);
  // Retried a period later, not at once (a failing disk must not be hammered every update).
  feed(loop.get(), 31);
  EXPECT_FALSE(loop->checkpointDue(250));
  EXPECT_TRUE(loop->checkpointDue(300));
}

TEST_F(CheckpointSafety, CompanionsCarryTheUpdatesAndAreRenamedBeforeTheCheckpoint) {
  const std::string ckpt = path("run.ckpt");
  auto loop = make(small(ckpt));
  for (int k = 0; k < 30; ++k) feed(loop.get(), k);
  std::string error;
  ASSERT_TRUE(loop->saveCheckpoint({}, 0, &error)) << error;
  const int64_t u1 = loop->learner().updates();
  ASSERT_GT(u1, 0);
  rl::WeightSnapshot inCheckpoint;
  ASSERT_TRUE(rl::loadCheckpointWeights(ckpt, &inCheckpoint, &error)) << error;
  EXPECT_EQ(inCheckpoint.version, static_cast<uint64_t>(u1));
  EXPECT_EQ(weightsVersion(ckpt + ".weights"), static_cast<uint64_t>(u1));
  EXPECT_EQ(yamlUpdates(ckpt + ".yaml"), u1);
  // The .weights file is the checkpoint's own first section.
  const std::vector<char> file = slurp(ckpt), weights = slurp(ckpt + ".weights");
  ASSERT_GT(file.size(), kContainerHeaderBytes + 8 + weights.size());
  EXPECT_TRUE(std::equal(weights.begin(), weights.end(), file.begin() + kContainerHeaderBytes + 8));

  // Make the checkpoint's own rename fail (a non-empty directory in its place): by then the
  // companions are in place, so they were renamed first, and they say the new count.
  for (int k = 30; k < 40; ++k) feed(loop.get(), k);
  const int64_t u2 = loop->learner().updates();
  ASSERT_GT(u2, u1);
  ASSERT_EQ(std::rename(ckpt.c_str(), path("old.ckpt").c_str()), 0);
  ASSERT_EQ(::mkdir(ckpt.c_str(), 0755), 0);
  spit(ckpt + "/x", "x");
  EXPECT_FALSE(loop->saveCheckpoint({}, 0, &error));
  EXPECT_TRUE(has(error, "cannot rename '" + ckpt + ".tmp' to '" + ckpt + "'")) << error;
  EXPECT_EQ(weightsVersion(ckpt + ".weights"), static_cast<uint64_t>(u2));
  EXPECT_EQ(yamlUpdates(ckpt + ".yaml"), u2);
  for (const char* ext : {".tmp", ".weights.tmp", ".yaml.tmp"}) EXPECT_FALSE(exists(ckpt + ext));

  // That is the window a kill between the renames leaves: the old checkpoint, newer companions.
  // A resume detects the mismatch and rewrites them from the checkpoint.
  ASSERT_EQ(std::system(("rm -rf '" + ckpt + "'").c_str()), 0);
  ASSERT_EQ(std::rename(path("old.ckpt").c_str(), ckpt.c_str()), 0);
  Settings resume = small(ckpt);
  resume.loop.resume = true;
  auto again = make(resume);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->learner().updates(), u1);
  EXPECT_EQ(weightsVersion(ckpt + ".weights"), static_cast<uint64_t>(u1));
  EXPECT_EQ(yamlUpdates(ckpt + ".yaml"), u1);
  ASSERT_EQ(again->startNotes().size(), 2u);
  EXPECT_TRUE(has(again->startNotes()[0], "rewrote '" + ckpt + ".weights'") &&
              has(again->startNotes()[0], "of " + std::to_string(u2) + " updates"))
      << again->startNotes()[0];
  EXPECT_TRUE(has(again->startNotes()[1], "rewrote '" + ckpt + ".yaml'")) << again->startNotes()[1];
}

// Two loops fed alike; one saves blocking, the other in the background while transitions and
// updates go on. Same checkpoint bytes; afterwards the same replay buffer.
TEST_F(CheckpointSafety, ABackgroundSaveIsTheBlockingOneWhileTrainingGoesOn) {
  const int64_t capacity = 250000;  // 11 MB, so the writer takes a moment
  const int filled = 200000, during = 400;
  auto settings = [&](const std::string& name) {
    Settings s = small(path(name), capacity);
    s.loop.learningStarts = filled - 200;  // a few hundred updates before the save, not 50000
    return s;
  };
  auto a = make(settings("a.ckpt"));
  auto b = make(settings("b.ckpt"));
  for (int k = 0; k < filled; ++k) {
    feed(a.get(), k);
    feed(b.get(), k);
  }
  ASSERT_EQ(a->learner().updates(), b->learner().updates());
  std::string error;
  ASSERT_TRUE(b->saveCheckpoint({'n', 'o', 'd', 'e'}, 0, &error)) << error;
  ASSERT_TRUE(a->startCheckpoint({'n', 'o', 'd', 'e'}, 0, &error)) << error;
  const bool busyAtOnce = a->checkpointBusy();
  const int64_t before = a->learner().updates();
  bool busyWhileTraining = false;
  for (int k = filled; k < filled + during; ++k) {
    feed(a.get(), k);
    busyWhileTraining = busyWhileTraining || a->checkpointBusy();
  }
  EXPECT_TRUE(a->checkpointPending());
  EXPECT_EQ(a->replay().sideCount(), during);
  EXPECT_GT(a->learner().updates(), before) << "updates stopped during the save";
  ASSERT_TRUE(a->finishCheckpoint(&error)) << error;
  std::printf("[ info     ] writer busy right after the start: %s, during the %d updates: %s\n",
              busyAtOnce ? "yes" : "no", during, busyWhileTraining ? "yes" : "no");
  EXPECT_EQ(slurp(path("a.ckpt")), slurp(path("b.ckpt")));
  EXPECT_EQ(slurp(path("a.ckpt.weights")), slurp(path("b.ckpt.weights")));
  EXPECT_EQ(a->stats().checkpointUpdates, before);

  // The side list joined the ring: b, given the same transitions directly, holds the same.
  for (int k = filled; k < filled + during; ++k) feed(b.get(), k);
  EXPECT_FALSE(a->replay().frozen());
  EXPECT_EQ(a->replay().sideCount(), 0);
  EXPECT_EQ(a->replay().added(), filled + during);
  EXPECT_EQ(a->stats().transitions, b->stats().transitions);
  EXPECT_EQ(a->learner().updates(), b->learner().updates()) << "the schedule held while frozen";
  ASSERT_EQ(a->replay().size(), b->replay().size());
  int64_t differ = 0;
  for (int64_t i = 0; i < a->replay().size(); ++i) {
    differ += a->replay().rewardAt(i) != b->replay().rewardAt(i) ||
              a->replay().terminalAt(i) != b->replay().terminalAt(i);
    for (int j = 0; j < 4; ++j) differ += a->replay().obsAt(i)[j] != b->replay().obsAt(i)[j];
  }
  EXPECT_EQ(differ, 0);
}

TEST_F(CheckpointSafety, AFullSideListWaitsForTheWriterAndLosesNothing) {
  const int64_t capacity = 300;  // so the side list holds 300 transitions too
  auto loop = make(small(path("run.ckpt"), capacity));
  for (int k = 0; k < 100; ++k) feed(loop.get(), k);
  std::string error;
  ASSERT_TRUE(loop->startCheckpoint({}, 0, &error)) << error;
  for (int k = 100; k < 550; ++k) feed(loop.get(), k);
  EXPECT_EQ(loop->stats().checkpointWaits, 1);
  EXPECT_TRUE(loop->checkpointPending());
  EXPECT_FALSE(loop->checkpointBusy());
  ASSERT_TRUE(loop->finishCheckpoint(&error)) << error;
  EXPECT_EQ(loop->replay().added(), 550);
  ASSERT_EQ(loop->replay().size(), capacity);
  for (int64_t i = 0; i < capacity; ++i)
    ASSERT_EQ(loop->replay().rewardAt(i), static_cast<float>(550 - capacity + i)) << i;
  EXPECT_FALSE(loop->finishCheckpoint(&error));  // nothing pending any more
  EXPECT_TRUE(has(error, "no checkpoint")) << error;
}

// A sink that keeps what it is sent, to compare streaming with the in-memory writer.
struct VectorSink : ByteSink {
  std::vector<char> bytes;
  bool write(const char* data, size_t n) override {
    bytes.insert(bytes.end(), data, data + n);
    return true;
  }
};

TEST(StreamedCheckpoint, IsByteForByteTheEncodedOne) {
  // The ring wrapped (head in the middle), so save() writes its two runs.
  rl::ReplayBuffer replay(4, 1, 64);
  for (int k = 0; k < 150; ++k) {
    const float o[4] = {float(k), 1, 2, 3}, a[1] = {0.5f}, n[4] = {3, 2, 1, float(k)};
    ASSERT_TRUE(replay.add(o, 4, a, 1, float(k), n, 4, k % 7 == 0, nullptr));
  }
  ByteWriter memory;
  replay.save(memory);
  for (size_t chunk : {size_t(1), size_t(7), size_t(64), size_t(1) << 20}) {
    VectorSink sink;
    ByteWriter stream(&sink, chunk);
    replay.save(stream);
    ASSERT_TRUE(stream.flush());
    EXPECT_EQ(sink.bytes, memory.bytes()) << "chunk " << chunk;
  }
  rl::LearnerConfig c = small("").learner;
  rl::Learner<float> learner(c);
  rl::ReplayBuffer r2(c.obsDim, c.actDim, 64);
  for (int k = 0; k < 100; ++k) {
    const float o[4] = {float(k), 1, 2, 3}, a[1] = {0.5f}, n[4] = {3, 2, 1, float(k)};
    ASSERT_TRUE(r2.add(o, 4, a, 1, float(k), n, 4, false, nullptr));
  }
  char dirTemplate[] = "/tmp/e2dc_streamed_XXXXXX";
  ASSERT_TRUE(mkdtemp(dirTemplate));
  const std::string file = std::string(dirTemplate) + "/x.ckpt";
  std::string error;
  ASSERT_TRUE(rl::saveCheckpoint(file, learner, r2, {'x'}, &error)) << error;
  EXPECT_EQ(slurp(file), rl::encodeCheckpoint(learner, r2, {'x'}));
  std::remove(file.c_str());
  ::rmdir(dirTemplate);
}

}  // namespace
}  // namespace train
}  // namespace e2dc
