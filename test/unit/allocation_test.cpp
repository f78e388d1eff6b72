// Hot paths allocate nothing: learner updates and UCB decisions run with a counting malloc hook
// switched on around them (the first call is a warm-up, as workspaces are sized once), on one
// thread and on two, in both precisions. oneDNN 2.6 builds a small argument map inside every
// primitive execute (its exec_ctx_t), which no caller can avoid: allocations made while a thread is
// inside that call (nn::inOneDnnCall()) are counted apart and printed; every other allocation must
// be zero.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "e2dc/nn/matmul.h"
#include "e2dc/rl/actor.h"
#include "e2dc/rl/learner.h"
#include "e2dc/rl/replay_buffer.h"
#include "e2dc/util/threads.h"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0}, libraryAllocations{0};
void note() {
  if (!counting.load(std::memory_order_relaxed)) return;
  if (e2dc::nn::inOneDnnCall()) {
    libraryAllocations.fetch_add(1);
  } else {
    allocations.fetch_add(1);
  }
}
}  // namespace

// Every allocation of this process goes through these (operator new calls malloc).
extern "C" void* malloc(size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  note();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  note();
  return __libc_realloc(p, n);
}
extern "C" int posix_memalign(void** out, size_t align, size_t n) {
  note();
  *out = __libc_memalign(align, n);
  return *out ? 0 : 12;
}
extern "C" void* aligned_alloc(size_t align, size_t n) {
  note();
  return __libc_memalign(align, n);
}

namespace e2dc {
namespace rl {
namespace {

struct Counting {
  Counting() {
    allocations = 0;
    libraryAllocations = 0;
    counting = true;
  }
  ~Counting() { counting = false; }
};

LearnerConfig config(Variant v) {
  LearnerConfig c;
  applyVariant(v, &c, nullptr);
  c.obsDim = 11;
  c.actDim = 3;
  c.hidden = 64;
  c.embedDim = 16;
  c.batchSize = 64;
  c.numQuantiles = 16;
  if (isDistributional(v)) {
    c.targetQuantiles = 8;
    c.targetActions = 4;
  }
  return c;
}

class NoAllocation : public ::testing::TestWithParam<std::tuple<Variant, int, nn::Precision>> {};

TEST_P(NoAllocation, LearnerUpdate) {
  LearnerConfig c = config(std::get<0>(GetParam()));
  c.precision = std::get<2>(GetParam());
  setThreads(std::get<1>(GetParam()));
  Learner<float> learner(c);
  ReplayBuffer replay(c.obsDim, c.actDim, 512);
  Rng rng(1);
  std::vector<float> o(c.obsDim), a(c.actDim);
  for (int i = 0; i < 512; ++i) {
    for (auto& v : o) v = static_cast<float>(rng.normal());
    for (auto& v : a) v = static_cast<float>(rng.uniform(-1, 1));
    ASSERT_TRUE(replay.add(o.data(), c.obsDim, a.data(), c.actDim, 1.f, o.data(), c.obsDim, false,
                           nullptr));
  }
  replay.reserveBatch(c.batchSize);
  Batch<float> batch;
  replay.sample(c.batchSize, rng, &batch);
  learner.update(batch);
  long seen;
  {
    Counting guard;
    for (int i = 0; i < 3; ++i) {
      replay.sample(c.batchSize, rng, &batch);
      learner.update(batch);
    }
    seen = allocations;
  }
  setThreads(1);
  EXPECT_EQ(seen, 0) << "allocations in 3 updates";
  std::printf("allocations inside oneDNN's execute calls in 3 updates: %ld\n",
              libraryAllocations.load());
}

// Every combination: an agent decides on actor_threads threads (agent_node's setThreads), and the
// actor of a bfloat16 learner's configuration (e2dc_train's) acts in float all the same.
TEST_P(NoAllocation, Decision) {
  LearnerConfig c = config(std::get<0>(GetParam()));
  c.precision = std::get<2>(GetParam());
  setThreads(std::get<1>(GetParam()));
  ActorConfig ac;
  applyVariant(c.variant, nullptr, &ac);
  Actor actor(c, ac);
  Rng rng(2);
  std::vector<float> obs(c.obsDim, 0.1f);
  actor.act(obs.data(), rng);
  long seen;
  {
    Counting guard;
    for (int i = 0; i < 5; ++i) actor.act(obs.data(), rng);
    actor.actDeterministic(obs.data());
    seen = allocations;
  }
  setThreads(1);
  EXPECT_EQ(seen, 0) << "allocations in 6 decisions";
  std::printf("allocations inside oneDNN's execute calls in 6 decisions: %ld\n",
              libraryAllocations.load());
}

// The hook does count: a vector allocation inside the guard is seen.
TEST(NoAllocationHook, CountsAnAllocation) {
  long seen;
  {
    Counting guard;
    std::vector<int>* v = new std::vector<int>(100);
    delete v;
    seen = allocations;
  }
  EXPECT_GE(seen, 2);
}

INSTANTIATE_TEST_SUITE_P(
    Variants, NoAllocation,
    ::testing::Combine(::testing::Values(Variant::kSac, Variant::kIqn, Variant::kE2dc),
                       ::testing::Values(1, 2),
                       ::testing::Values(nn::Precision::kFloat, nn::Precision::kBfloat16)));

}  // namespace
}  // namespace rl
}  // namespace e2dc
