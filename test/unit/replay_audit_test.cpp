// Tests of the replay audit: a buffer of distinct transitions has no duplicates, copies are
// counted (once per extra copy), and transitions that differ in one field are not copies.
#include "e2dc/rl/replay_audit.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace e2dc {
namespace rl {
namespace {

void add(ReplayBuffer* r, float x, float a = 0.5f, float reward = 1.f, bool terminal = false) {
  const std::vector<float> obs{x, 2 * x}, next{x + 1, 2 * x + 1}, act{a};
  std::string error;
  ASSERT_TRUE(r->add(obs.data(), 2, act.data(), 1, reward, next.data(), 2, terminal, &error))
      << error;
}

TEST(ReplayAudit, CountsEveryExtraCopyAndNothingElse) {
  ReplayBuffer r(2, 1, 100);
  for (int i = 0; i < 20; ++i) add(&r, static_cast<float>(i));
  EXPECT_EQ(duplicateTransitions(r), 0);
  add(&r, 3.f);
  add(&r, 3.f);
  add(&r, 7.f);
  EXPECT_EQ(duplicateTransitions(r), 3);
  // One field different: not a copy.
  add(&r, 5.f, 0.25f);
  add(&r, 5.f, 0.5f, 2.f);
  add(&r, 5.f, 0.5f, 1.f, /*terminal=*/true);
  EXPECT_EQ(duplicateTransitions(r), 3);
}

TEST(ReplayAudit, LooksAtTheRingAsItIsAfterWrapping) {
  ReplayBuffer r(2, 1, 10);
  for (int i = 0; i < 10; ++i) add(&r, static_cast<float>(i));
  add(&r, 0.f);  // replaces the oldest, which it equals: still one of each
  EXPECT_EQ(duplicateTransitions(r), 0);
  add(&r, 9.f);
  EXPECT_EQ(duplicateTransitions(r), 1);
  EXPECT_EQ(duplicateTransitions(ReplayBuffer(2, 1, 10)), 0);
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
