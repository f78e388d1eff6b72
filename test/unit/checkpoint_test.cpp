// Tests of whole-learner checkpoints: an interrupted and resumed run is bit-identical to an
// uninterrupted one, and damaged or mismatched files are refused without changing anything.
#include "e2dc/rl/checkpoint.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/util/binary_io.h"

namespace e2dc {
namespace rl {
namespace {

LearnerConfig smallConfig(uint64_t seed = 1, int hidden = 16) {
  LearnerConfig c;
  c.obsDim = 3;
  c.actDim = 1;
  c.hidden = hidden;
  c.embedDim = 8;
  c.batchSize = 8;
  c.numQuantiles = 4;
  applyVariant(Variant::kE2dc, &c, nullptr);
  c.targetQuantiles = 4;
  c.targetActions = 2;
  c.seed = seed;
  return c;
}

// ~50 random transitions from a seeded generator.
void fill(ReplayBuffer* b, uint64_t seed, int count = 50) {
  Rng rng(seed);
  for (int k = 0; k < count; ++k) {
    float obs[3], act[1], next[3];
    for (float& v : obs) v = static_cast<float>(rng.uniform(-1, 1));
    act[0] = static_cast<float>(rng.uniform(-1, 1));
    for (float& v : next) v = static_cast<float>(rng.uniform(-1, 1));
    const float reward = static_cast<float>(rng.normal());
    std::string error;
    ASSERT_TRUE(
        b->add(obs, b->obsDim(), act, 1, reward, next, b->obsDim(), rng.uniform() < 0.1, &error))
        << error;
  }
}

std::vector<char> rngBytes(const Rng& rng) {
  ByteWriter w;
  for (uint64_t s : rng.state()) w.put(s);
  return w.bytes();
}

bool rngFromBytes(const std::vector<char>& bytes, Rng* rng) {
  ByteReader r(bytes.data(), bytes.size());
  std::array<uint64_t, Rng::kStateWords> st;
  for (auto& s : st)
    if (!r.get(&s)) return false;
  rng->setState(st);
  return r.remaining() == 0;
}

std::vector<char> learnerBytes(const Learner<float>& l) {
  ByteWriter w;
  saveLearnerState(l, w);
  return w.bytes();
}

std::vector<char> replayBytes(const ReplayBuffer& b) {
  ByteWriter w;
  b.save(w);
  return w.bytes();
}

std::vector<char> readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeFile(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

bool fileExists(const std::string& path) {
  return std::ifstream(path).good();
}

struct Losses {
  double c0, c1, pi, alpha;
  bool operator==(const Losses& o) const {
    return c0 == o.c0 && c1 == o.c1 && pi == o.pi && alpha == o.alpha;
  }
};

std::vector<Losses> train(Learner<float>* learner, ReplayBuffer* replay, Rng* sampler, int n) {
  std::vector<Losses> out;
  Batch<float> batch;
  for (int i = 0; i < n; ++i) {
    replay->sample(learner->config().batchSize, *sampler, &batch);
    const UpdateStats s = learner->update(batch);
    out.push_back({s.criticLoss[0], s.criticLoss[1], s.policyLoss, s.alpha});
  }
  return out;
}

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "e2dc_ckpt_XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    ASSERT_NE(mkdtemp(buf.data()), nullptr);
    dir_ = buf.data();
  }
  void TearDown() override {
    for (const std::string& f : files_) std::remove(f.c_str());
    rmdir(dir_.c_str());
  }
  std::string path(const std::string& name) {
    files_.push_back(dir_ + "/" + name);
    files_.push_back(dir_ + "/" + name + ".tmp");
    return files_[files_.size() - 2];
  }
  std::string dir_;
  std::vector<std::string> files_;
};

// Two learners with the same seed trained on the same batches end with the same bits wherever the
// heap put their buffers. (Regression test: with -march=native, Eigen's vectorised reductions such
// as `db += dY.colwise().sum()` in src/nn/linear.cpp sum in an order that depends on a buffer's
// alignment; with malloc-aligned std::vector buffers 13 of these 16 heap layouts gave other bits.)
TEST_F(CheckpointTest, SameSeedSameBitsWhateverTheHeap) {
  auto run = [](int junkBlocks) {
    // Shift the heap so that the learner's buffers land at other alignments.
    std::vector<std::unique_ptr<char[]>> junk;
    for (int i = 0; i < junkBlocks; ++i) junk.emplace_back(new char[8 + 4 * i]);
    Learner<float> learner(smallConfig());
    ReplayBuffer replay(3, 1, 100);
    fill(&replay, 42);
    Rng sampler(99);
    train(&learner, &replay, &sampler, 6);
    return learnerBytes(learner);
  };
  const std::vector<char> reference = run(0);
  int differing = 0;
  for (int junk = 1; junk <= 16; ++junk) differing += run(junk) != reference;
  EXPECT_EQ(differing, 0) << differing << " of 16 heap layouts gave other bits";
}

TEST_F(CheckpointTest, ResumeIsBitIdentical) {
  const int k = 6;
  // The uninterrupted run: 2k updates.
  Learner<float> straight(smallConfig());
  ReplayBuffer straightReplay(3, 1, 100);
  fill(&straightReplay, 42);
  Rng straightSampler(99);
  const std::vector<Losses> straightLosses =
      train(&straight, &straightReplay, &straightSampler, 2 * k);

  // The interrupted run: k updates, save, load into fresh objects, k more.
  const std::string file = path("run.ckpt");
  std::vector<Losses> resumedLosses;
  {
    Learner<float> first(smallConfig());
    ReplayBuffer firstReplay(3, 1, 100);
    fill(&firstReplay, 42);
    Rng sampler(99);
    resumedLosses = train(&first, &firstReplay, &sampler, k);
    std::string error;
    ASSERT_TRUE(saveCheckpoint(file, first, firstReplay, rngBytes(sampler), &error)) << error;
    EXPECT_FALSE(fileExists(file + ".tmp")) << "temporary file left behind";
    // What follows must not depend on these objects: train them on, differently.
    train(&first, &firstReplay, &sampler, 3);
  }
  // A fresh learner of another seed (every state it starts with must be overwritten), an empty
  // buffer of a larger capacity.
  Learner<float> resumed(smallConfig(/*seed=*/777));
  ReplayBuffer resumedReplay(3, 1, 200);
  std::vector<char> extra;
  std::string error;
  ASSERT_TRUE(loadCheckpoint(file, &resumed, &resumedReplay, &extra, &error)) << error;
  EXPECT_EQ(resumed.updates(), k);
  EXPECT_EQ(resumedReplay.size(), 50);
  Rng sampler(0);
  ASSERT_TRUE(rngFromBytes(extra, &sampler));
  const std::vector<Losses> more = train(&resumed, &resumedReplay, &sampler, k);
  resumedLosses.insert(resumedLosses.end(), more.begin(), more.end());

  ASSERT_EQ(resumedLosses.size(), straightLosses.size());
  for (size_t i = 0; i < straightLosses.size(); ++i) {
    EXPECT_EQ(resumedLosses[i].c0, straightLosses[i].c0) << "update " << i;
    EXPECT_EQ(resumedLosses[i].c1, straightLosses[i].c1) << "update " << i;
    EXPECT_EQ(resumedLosses[i].pi, straightLosses[i].pi) << "update " << i;
    EXPECT_EQ(resumedLosses[i].alpha, straightLosses[i].alpha) << "update " << i;
  }
  EXPECT_EQ(resumed.updates(), straight.updates());
  const WeightSnapshot a = resumed.snapshot(), b = straight.snapshot();
  EXPECT_EQ(a.version, b.version);
  ASSERT_EQ(a.data.size(), b.data.size());
  EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)), 0);
  for (size_t i = 0; i < a.data.size(); ++i) {
    EXPECT_EQ(a.data[i], b.data[i]) << "parameter " << i;
    if (a.data[i] != b.data[i]) break;
  }
  // Everything else too: targets, Adam moments, temperature, generator; and the replay buffer.
  EXPECT_TRUE(learnerBytes(resumed) == learnerBytes(straight));
  EXPECT_TRUE(replayBytes(resumedReplay) == replayBytes(straightReplay));
  EXPECT_TRUE(sampler == straightSampler);
  // The resumed run really trained: parameters differ from a fresh learner's.
  Learner<float> fresh(smallConfig());
  EXPECT_FALSE(fresh.snapshot().data == a.data);
}

TEST_F(CheckpointTest, ExtraBlockRoundTrip) {
  Learner<float> learner(smallConfig());
  ReplayBuffer replay(3, 1, 10);
  const std::string file = path("extra.ckpt");
  const std::vector<char> extra = {'a', '\0', 'b', '\xff'};
  std::string error;
  ASSERT_TRUE(saveCheckpoint(file, learner, replay, extra, &error)) << error;
  Learner<float> other(smallConfig(3));
  ReplayBuffer otherReplay(3, 1, 10);
  std::vector<char> got = {'x'};
  ASSERT_TRUE(loadCheckpoint(file, &other, &otherReplay, &got, &error)) << error;
  EXPECT_EQ(got, extra);
  EXPECT_TRUE(learnerBytes(other) == learnerBytes(learner));
  // A null extra pointer is allowed.
  ASSERT_TRUE(loadCheckpoint(file, &other, &otherReplay, nullptr, &error)) << error;
}

// The target of every refused load: a trained learner, a filled buffer and an extra block.
class CheckpointRefusal : public CheckpointTest {
 protected:
  void SetUp() override {
    CheckpointTest::SetUp();
    learner_ = std::make_unique<Learner<float>>(smallConfig(5));
    replay_ = std::make_unique<ReplayBuffer>(3, 1, 100);
    fill(replay_.get(), 8, 20);
    Rng sampler(3);
    train(learner_.get(), replay_.get(), &sampler, 2);
    before_ = learnerBytes(*learner_);
    replayBefore_ = replayBytes(*replay_);
    snapBefore_ = learner_->snapshot().data;

    // A good checkpoint from another learner of the same sizes.
    Learner<float> source(smallConfig(1));
    ReplayBuffer sourceReplay(3, 1, 100);
    fill(&sourceReplay, 42);
    Rng s(4);
    train(&source, &sourceReplay, &s, 3);
    good_ = path("good.ckpt");
    std::string error;
    ASSERT_TRUE(saveCheckpoint(good_, source, sourceReplay, {'x', 'y'}, &error)) << error;
    goodBytes_ = readFile(good_);
    ASSERT_GT(goodBytes_.size(), 32u + 100u);
  }

  // Loads `file`; expects refusal with `word` in the message and the target untouched.
  void expectRefused(const std::string& file, const std::string& word) {
    std::vector<char> extra = {'k', 'e', 'e', 'p'};
    std::string error;
    EXPECT_FALSE(loadCheckpoint(file, learner_.get(), replay_.get(), &extra, &error));
    EXPECT_NE(error.find(word), std::string::npos)
        << "error '" << error << "' lacks '" << word << "'";
    EXPECT_TRUE(learnerBytes(*learner_) == before_) << "learner changed by a refused load";
    EXPECT_TRUE(learner_->snapshot().data == snapBefore_);
    EXPECT_TRUE(replayBytes(*replay_) == replayBefore_) << "replay changed by a refused load";
    EXPECT_EQ(extra, std::vector<char>({'k', 'e', 'e', 'p'}));
  }
  void expectRefusedBytes(const std::vector<char>& bytes, const std::string& word) {
    const std::string file = path("bad.ckpt");
    writeFile(file, bytes);
    expectRefused(file, word);
  }

  std::unique_ptr<Learner<float>> learner_;
  std::unique_ptr<ReplayBuffer> replay_;
  std::vector<char> before_, replayBefore_;
  std::vector<float> snapBefore_;
  std::string good_;
  std::vector<char> goodBytes_;
};

TEST_F(CheckpointRefusal, GoodFileIsAccepted) {
  std::vector<char> extra;
  std::string error;
  EXPECT_TRUE(loadCheckpoint(good_, learner_.get(), replay_.get(), &extra, &error)) << error;
  EXPECT_EQ(extra, std::vector<char>({'x', 'y'}));
  EXPECT_EQ(learner_->updates(), 3);
  EXPECT_EQ(replay_->size(), 50);
}

TEST_F(CheckpointRefusal, MissingFile) {
  expectRefused(dir_ + "/does_not_exist.ckpt", "open");
}

TEST_F(CheckpointRefusal, Truncated) {
  const size_t header = 32;  // magic 8, version 4, reserved 4, size 8, checksum 8
  for (size_t cut : {size_t(0), size_t(5), size_t(8), size_t(20), header, header + 1, header + 100,
                     goodBytes_.size() / 2, goodBytes_.size() - 1}) {
    SCOPED_TRACE("truncated at " + std::to_string(cut) + " of " +
                 std::to_string(goodBytes_.size()));
    expectRefusedBytes(std::vector<char>(goodBytes_.begin(), goodBytes_.begin() + cut),
                       "truncated");
  }
}

TEST_F(CheckpointRefusal, TrailingGarbage) {
  std::vector<char> bytes = goodBytes_;
  bytes.push_back('z');
  expectRefusedBytes(bytes, "corrupt");
}

TEST_F(CheckpointRefusal, FlippedPayloadByte) {
  const size_t header = 32;
  for (size_t at :
       {header, header + 7, header + 1000, goodBytes_.size() / 2, goodBytes_.size() - 1}) {
    SCOPED_TRACE("flipped byte " + std::to_string(at));
    std::vector<char> bytes = goodBytes_;
    bytes[at] ^= 0x10;
    expectRefusedBytes(bytes, "checksum");
  }
}

TEST_F(CheckpointRefusal, FlippedChecksumByte) {
  std::vector<char> bytes = goodBytes_;
  bytes[24] ^= 0x01;  // first byte of the stored checksum
  expectRefusedBytes(bytes, "checksum");
}

TEST_F(CheckpointRefusal, WrongMagic) {
  std::vector<char> bytes = goodBytes_;
  bytes[0] = 'X';
  expectRefusedBytes(bytes, "magic");
  bytes = goodBytes_;
  bytes[7] = 't';
  expectRefusedBytes(bytes, "magic");
}

TEST_F(CheckpointRefusal, WrongFormatVersion) {
  for (uint32_t v : {kCheckpointFormatVersion + 1, uint32_t(0), uint32_t(0xffffffffu)}) {
    std::vector<char> bytes = goodBytes_;
    std::memcpy(bytes.data() + 8, &v, sizeof v);
    expectRefusedBytes(bytes, "version");
  }
}

TEST_F(CheckpointRefusal, OtherHiddenSize) {
  Learner<float> wide(smallConfig(1, /*hidden=*/32));
  ReplayBuffer replay(3, 1, 100);
  fill(&replay, 42);
  const std::string file = path("wide.ckpt");
  std::string error;
  ASSERT_TRUE(saveCheckpoint(file, wide, replay, {}, &error)) << error;
  expectRefused(file, "hidden");
}

TEST_F(CheckpointRefusal, OtherVariant) {
  LearnerConfig c = smallConfig(1);
  c.variant = Variant::kIqnMtv;  // same sizes, same networks, another variant
  Learner<float> other(c);
  ReplayBuffer replay(3, 1, 100);
  const std::string file = path("variant.ckpt");
  std::string error;
  ASSERT_TRUE(saveCheckpoint(file, other, replay, {}, &error)) << error;
  expectRefused(file, "variant");
}

TEST_F(CheckpointRefusal, OtherTargetActions) {
  LearnerConfig c = smallConfig(1);
  c.targetActions = 3;
  Learner<float> other(c);
  ReplayBuffer replay(3, 1, 100);
  const std::string file = path("k.ckpt");
  std::string error;
  ASSERT_TRUE(saveCheckpoint(file, other, replay, {}, &error)) << error;
  expectRefused(file, "target_actions");
}

// The critic's values are returns discounted by gamma: another gamma is another learner.
TEST_F(CheckpointRefusal, OtherGamma) {
  LearnerConfig c = smallConfig(1);
  c.gamma = 0.95;
  Learner<float> other(c);
  ReplayBuffer replay(3, 1, 100);
  const std::string file = path("gamma.ckpt");
  std::string error;
  ASSERT_TRUE(saveCheckpoint(file, other, replay, {}, &error)) << error;
  expectRefused(file, "gamma = 0.95, this learner 0.99");
}

// The learner section is fine but the replay section does not fit: the learner must stay as it
// was (every section is checked before any is applied).
TEST_F(CheckpointRefusal, BadReplaySectionLeavesLearnerUntouched) {
  Learner<float> source(smallConfig(1));
  ReplayBuffer otherDims(4, 1, 100);  // obs 4, the target buffer has obs 3
  fill(&otherDims, 9, 10);
  const std::string file = path("replay.ckpt");
  std::string error;
  ASSERT_TRUE(saveCheckpoint(file, source, otherDims, {}, &error)) << error;
  expectRefused(file, "replay buffer");

  // A replay buffer with more transitions than the target's capacity (100).
  ReplayBuffer big(3, 1, 200);
  fill(&big, 1, 150);
  const std::string file2 = path("big.ckpt");
  ASSERT_TRUE(saveCheckpoint(file2, source, big, {}, &error)) << error;
  expectRefused(file2, "capacity");
}

TEST_F(CheckpointRefusal, SaveToUnwritablePathFails) {
  std::string error;
  EXPECT_FALSE(saveCheckpoint(dir_ + "/no/such/dir/x.ckpt", *learner_, *replay_, {}, &error));
  EXPECT_NE(error.find("cannot write"), std::string::npos) << error;
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
