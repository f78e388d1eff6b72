// Tests of the replay ring: wrap-around, refusal of bad transitions, uniform seeded sampling, and
// the save/load round trip.
#include "e2dc/rl/replay_buffer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "e2dc/util/binary_io.h"

namespace e2dc {
namespace rl {
namespace {

// Transition k: obs = [k, k + 0.5, -k], action = [k / 100, -k / 100], reward = 10 k,
// next obs = [k + 1, k + 1.5, -k - 1], terminal when k is a multiple of 3.
void addTransition(ReplayBuffer* b, int k) {
  const float obs[3] = {float(k), k + 0.5f, -float(k)};
  const float act[2] = {k / 100.f, -k / 100.f};
  const float next[3] = {k + 1.f, k + 1.5f, -k - 1.f};
  std::string error;
  ASSERT_TRUE(b->add(obs, 3, act, 2, 10.f * k, next, 3, k % 3 == 0, &error)) << error;
}

// Checks that slot i holds transition k, field by field.
void expectTransition(const ReplayBuffer& b, int64_t i, int k) {
  EXPECT_EQ(b.obsAt(i)[0], float(k)) << "slot " << i;
  EXPECT_EQ(b.obsAt(i)[1], k + 0.5f);
  EXPECT_EQ(b.obsAt(i)[2], -float(k));
  EXPECT_EQ(b.actionAt(i)[0], k / 100.f);
  EXPECT_EQ(b.actionAt(i)[1], -k / 100.f);
  EXPECT_EQ(b.rewardAt(i), 10.f * k);
  EXPECT_EQ(b.nextObsAt(i)[0], k + 1.f);
  EXPECT_EQ(b.nextObsAt(i)[2], -k - 1.f);
  EXPECT_EQ(b.terminalAt(i), k % 3 == 0);
}

TEST(ReplayBuffer, ConstructorRefusesBadSizes) {
  EXPECT_THROW(ReplayBuffer(0, 1, 10), std::invalid_argument);
  EXPECT_THROW(ReplayBuffer(3, 0, 10), std::invalid_argument);
  EXPECT_THROW(ReplayBuffer(3, 2, 0), std::invalid_argument);
}

TEST(ReplayBuffer, RingWrapsAtCapacity) {
  ReplayBuffer b(3, 2, 5);
  EXPECT_EQ(b.size(), 0);
  for (int k = 0; k < 3; ++k) addTransition(&b, k);
  EXPECT_EQ(b.size(), 3);
  for (int i = 0; i < 3; ++i) expectTransition(b, i, i);
  for (int k = 3; k < 8; ++k) addTransition(&b, k);
  // 8 added into 5 slots: 0, 1, 2 overwritten, 3 is the oldest kept.
  EXPECT_EQ(b.size(), 5);
  EXPECT_EQ(b.capacity(), 5);
  EXPECT_EQ(b.added(), 8);
  for (int i = 0; i < 5; ++i) expectTransition(b, i, 3 + i);
  for (int k = 8; k < 23; ++k) addTransition(&b, k);
  EXPECT_EQ(b.size(), 5);
  EXPECT_EQ(b.added(), 23);
  for (int i = 0; i < 5; ++i) expectTransition(b, i, 18 + i);
}

TEST(ReplayBuffer, RefusesBadTransitionsNamingTheField) {
  ReplayBuffer b(3, 2, 10);
  addTransition(&b, 1);
  const float obs[3] = {1, 2, 3}, act[2] = {0.1f, 0.2f}, next[3] = {4, 5, 6};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float badObs[3] = {1, nan, 3}, badAct[2] = {0.1f, -inf}, badNext[3] = {4, 5, inf};
  struct Case {
    const char* what;
    const float* o;
    int ol;
    const float* a;
    int al;
    float r;
    const float* n;
    int nl;
    const char* word;
  };
  const Case cases[] = {
      {"short obs", obs, 2, act, 2, 1.f, next, 3, "observation has 2 values"},
      {"long action", obs, 3, act, 3, 1.f, next, 3, "action has 3 values"},
      {"short next obs", obs, 3, act, 2, 1.f, next, 1, "next observation has 1 values"},
      {"NaN obs", badObs, 3, act, 2, 1.f, next, 3, "observation[1]"},
      {"Inf action", obs, 3, badAct, 2, 1.f, next, 3, "action[1]"},
      {"Inf next obs", obs, 3, act, 2, 1.f, badNext, 3, "next observation[2]"},
      {"NaN reward", obs, 3, act, 2, nan, next, 3, "reward"},
      {"Inf reward", obs, 3, act, 2, -inf, next, 3, "reward"},
  };
  for (const Case& c : cases) {
    std::string error;
    EXPECT_FALSE(b.add(c.o, c.ol, c.a, c.al, c.r, c.n, c.nl, false, &error)) << c.what;
    EXPECT_NE(error.find(c.word), std::string::npos)
        << c.what << ": error '" << error << "' lacks '" << c.word << "'";
    // An observation problem is not reported as a next-observation one and vice versa.
    if (std::string(c.what).find("next") == std::string::npos &&
        std::string(c.what).find("obs") != std::string::npos) {
      EXPECT_EQ(error.find("next"), std::string::npos) << c.what << ": " << error;
    }
    EXPECT_EQ(b.size(), 1) << c.what;
    EXPECT_EQ(b.added(), 1) << c.what;
    EXPECT_FALSE(b.add(c.o, c.ol, c.a, c.al, c.r, c.n, c.nl, false, nullptr));
  }
  expectTransition(b, 0, 1);  // the kept transition is untouched
}

TEST(ReplayBuffer, SampleOfEmptyBufferThrows) {
  ReplayBuffer b(3, 2, 4);
  Rng rng(1);
  Batch<float> batch;
  EXPECT_THROW(b.sample(2, rng, &batch), std::logic_error);
}

// Each sampled row is one whole transition, and only kept transitions are drawn.
TEST(ReplayBuffer, SampledRowsAreWholeKeptTransitions) {
  ReplayBuffer b(3, 2, 10);
  for (int k = 0; k < 15; ++k) addTransition(&b, k);  // keeps 5..14
  Rng rng(3);
  Batch<float> batch;
  b.reserveBatch(4);
  b.sample(64, rng, &batch);  // larger than reserved: grows
  ASSERT_EQ(batch.size, 64);
  std::vector<int> seen(15, 0);
  for (int r = 0; r < 64; ++r) {
    const int k = static_cast<int>(batch.obs[r * 3]);
    ASSERT_GE(k, 5) << "sampled an overwritten transition";
    ASSERT_LE(k, 14);
    ++seen[k];
    EXPECT_EQ(batch.obs[r * 3 + 1], k + 0.5f);
    EXPECT_EQ(batch.obs[r * 3 + 2], -float(k));
    EXPECT_EQ(batch.action[r * 2], k / 100.f);
    EXPECT_EQ(batch.action[r * 2 + 1], -k / 100.f);
    EXPECT_EQ(batch.reward[r], 10.f * k);
    EXPECT_EQ(batch.nextObs[r * 3], k + 1.f);
    EXPECT_EQ(batch.nextObs[r * 3 + 2], -k - 1.f);
    EXPECT_EQ(batch.terminal[r], k % 3 == 0 ? 1.f : 0.f);
  }
  int distinct = 0;
  for (int k = 5; k < 15; ++k) distinct += seen[k] > 0;
  EXPECT_GE(distinct, 8);  // 64 draws from 10: missing more than two would be very unlikely
}

// Sampling is uniform with replacement: a chi-square statistic over 10 slots (9 degrees of
// freedom, mean 9, sd ~4.2) stays far below 60. A sampler stuck on slot 0 gives ~180000, one that
// only draws the first half gives 20000.
TEST(ReplayBuffer, SamplingIsUniformWithReplacement) {
  for (int fill : {10, 17}) {  // full, and wrapped
    ReplayBuffer b(3, 2, 10);
    for (int k = 0; k < fill; ++k) addTransition(&b, k);
    const int first = fill - 10;
    Rng rng(123 + fill);
    Batch<float> batch;
    std::vector<int> count(10, 0);
    const int draws = 20000, per = 500;
    for (int i = 0; i < draws / per; ++i) {
      b.sample(per, rng, &batch);
      for (int r = 0; r < per; ++r) ++count[static_cast<int>(batch.obs[r * 3]) - first];
    }
    const double expected = draws / 10.0;
    double chi2 = 0;
    for (int c : count) chi2 += (c - expected) * (c - expected) / expected;
    EXPECT_LT(chi2, 60.0) << "fill " << fill;
    for (int s = 0; s < 10; ++s) EXPECT_GT(count[s], 0) << "slot " << s << " never sampled";
    // With replacement: a batch larger than the buffer is fine and must repeat.
    b.sample(25, rng, &batch);
    EXPECT_EQ(batch.size, 25);
  }
}

TEST(ReplayBuffer, SamplingIsSeeded) {
  ReplayBuffer b(3, 2, 50);
  for (int k = 0; k < 50; ++k) addTransition(&b, k);
  auto draw = [&](uint64_t seed) {
    Rng rng(seed);
    Batch<float> batch;
    b.sample(32, rng, &batch);
    return std::vector<float>(batch.obs, batch.obs + 32 * 3);
  };
  const std::vector<float> a = draw(7);
  EXPECT_EQ(a, draw(7));
  EXPECT_NE(a, draw(8));
  // The generator advances: two batches from one generator differ.
  Rng rng(7);
  Batch<float> batch;
  b.sample(32, rng, &batch);
  const std::vector<float> first(batch.obs, batch.obs + 32 * 3);
  EXPECT_EQ(first, a);
  b.sample(32, rng, &batch);
  EXPECT_NE(std::vector<float>(batch.obs, batch.obs + 32 * 3), a);
}

std::vector<char> saved(const ReplayBuffer& b) {
  ByteWriter w;
  b.save(w);
  return w.bytes();
}

TEST(ReplayBuffer, SaveLoadRoundTrip) {
  ReplayBuffer a(3, 2, 6);
  for (int k = 0; k < 9; ++k) addTransition(&a, k);  // wrapped: keeps 3..8
  const std::vector<char> bytes = saved(a);

  for (int64_t capacity : {6, 10}) {
    ReplayBuffer b(3, 2, capacity);
    addTransition(&b, 100);  // replaced by the load
    ByteReader r(bytes.data(), bytes.size());
    std::string error;
    ASSERT_TRUE(b.load(r, &error)) << error;
    EXPECT_EQ(r.remaining(), 0u);
    EXPECT_EQ(b.size(), 6);
    EXPECT_EQ(b.added(), 9);
    for (int i = 0; i < 6; ++i) expectTransition(b, i, 3 + i);
    // Saving again gives the same bytes.
    EXPECT_EQ(saved(b), bytes) << "capacity " << capacity;
    // And the ring continues where it was: the next add goes after the newest.
    addTransition(&b, 9);
    EXPECT_EQ(b.added(), 10);
    if (capacity == 6) {
      EXPECT_EQ(b.size(), 6);
      for (int i = 0; i < 6; ++i) expectTransition(b, i, 4 + i);
    } else {
      EXPECT_EQ(b.size(), 7);
      for (int i = 0; i < 7; ++i) expectTransition(b, i, 3 + i);
    }
  }
  // Loaded and original sample the same batches from the same seed.
  ReplayBuffer b(3, 2, 6);
  ByteReader r(bytes.data(), bytes.size());
  ASSERT_TRUE(b.load(r, nullptr));
  Rng r1(5), r2(5);
  Batch<float> ba, bb;
  a.sample(16, r1, &ba);
  b.sample(16, r2, &bb);
  EXPECT_EQ(std::vector<float>(ba.obs, ba.obs + 48), std::vector<float>(bb.obs, bb.obs + 48));
}

TEST(ReplayBuffer, EmptyRoundTrip) {
  ReplayBuffer a(3, 2, 4), b(3, 2, 4);
  const std::vector<char> bytes = saved(a);
  ByteReader r(bytes.data(), bytes.size());
  std::string error;
  ASSERT_TRUE(b.load(r, &error)) << error;
  EXPECT_EQ(b.size(), 0);
  addTransition(&b, 1);
  expectTransition(b, 0, 1);
}

// A refused load changes nothing.
void expectLoadRefused(ReplayBuffer* b, const std::vector<char>& bytes, const std::string& word) {
  const std::vector<char> before = saved(*b);
  for (bool validateOnly : {true, false}) {
    ByteReader r(bytes.data(), bytes.size());
    std::string error;
    EXPECT_FALSE(b->load(r, &error, validateOnly));
    EXPECT_NE(error.find(word), std::string::npos)
        << "error '" << error << "' lacks '" << word << "'";
    EXPECT_EQ(saved(*b), before);
  }
}

TEST(ReplayBuffer, LoadRefusesOtherDimensions) {
  ReplayBuffer a(3, 2, 6);
  for (int k = 0; k < 4; ++k) addTransition(&a, k);
  const std::vector<char> bytes = saved(a);
  ReplayBuffer otherObs(4, 2, 6), otherAct(3, 1, 6);
  for (ReplayBuffer* b : {&otherObs, &otherAct}) {
    const float o[4] = {9, 9, 9, 9}, x[2] = {0.5f, 0.5f};
    ASSERT_TRUE(b->add(o, b->obsDim(), x, b->actDim(), 1.f, o, b->obsDim(), false, nullptr));
    expectLoadRefused(b, bytes, "obs 3 / act 2");
    EXPECT_EQ(b->size(), 1);
  }
  // A buffer too small for the saved transitions.
  ReplayBuffer small(3, 2, 3);
  addTransition(&small, 50);
  expectLoadRefused(&small, bytes, "capacity");
}

TEST(ReplayBuffer, LoadRefusesTruncatedData) {
  ReplayBuffer a(3, 2, 6);
  for (int k = 0; k < 5; ++k) addTransition(&a, k);
  const std::vector<char> bytes = saved(a);
  ReplayBuffer b(3, 2, 6);
  addTransition(&b, 77);
  for (size_t cut : {size_t(0), size_t(3), size_t(8), size_t(24), size_t(30), bytes.size() / 2,
                     bytes.size() - 1}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    std::vector<char> part(bytes.begin(), bytes.begin() + cut);
    expectLoadRefused(&b, part, "truncated");
  }
  expectTransition(b, 0, 77);
}

TEST(ReplayBuffer, LoadRefusesNonFiniteValues) {
  ReplayBuffer a(3, 2, 6);
  for (int k = 0; k < 5; ++k) addTransition(&a, k);
  std::vector<char> bytes = saved(a);
  // Layout: i32 obs, i32 act, i64 size, i64 added, then u64 count and the obs floats.
  const size_t firstObs = 4 + 4 + 8 + 8 + 8;
  float v;
  std::memcpy(&v, bytes.data() + firstObs + 4, sizeof v);
  ASSERT_EQ(v, 0.5f);  // transition 0, obs[1]
  v = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytes.data() + firstObs + 4, &v, sizeof v);
  ReplayBuffer b(3, 2, 6);
  expectLoadRefused(&b, bytes, "non-finite");
  EXPECT_EQ(b.size(), 0);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
