// The transition inbox's queue: bounded in bytes, in order, counting what it drops.
#include "e2dc/util/byte_bounded_queue.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace e2dc {
namespace {

TEST(ByteBoundedQueue, DropsWhatWouldExceedTheBudget) {
  ByteBoundedQueue<std::string> q(100);
  EXPECT_TRUE(q.push("a", 60));
  EXPECT_FALSE(q.push("b", 41));  // 101 > 100
  EXPECT_TRUE(q.push("c", 40));
  EXPECT_FALSE(q.push("huge", size_t(40) << 20));  // one 40 MB message: refused whole
  EXPECT_EQ(q.bytes(), 100u);
  EXPECT_EQ(q.dropped(), 2u);
  std::string s;
  ASSERT_TRUE(q.pop(&s));
  EXPECT_EQ(s, "a");
  EXPECT_EQ(q.bytes(), 40u);
  EXPECT_TRUE(q.push("d", 60));  // room again
  ASSERT_TRUE(q.pop(&s));
  EXPECT_EQ(s, "c");
  ASSERT_TRUE(q.pop(&s));
  EXPECT_EQ(s, "d");
  EXPECT_FALSE(q.pop(&s));
  EXPECT_EQ(q.bytes(), 0u);
}

// A flood of large items while the consumer stalls (20 x 40 MB) costs at most the budget.
TEST(ByteBoundedQueue, AFloodOfLargeItemsCostsAtMostTheBudget) {
  const size_t budget = size_t(64) << 20;
  ByteBoundedQueue<int> q(budget);
  std::thread producer([&] {
    for (int i = 0; i < 20; ++i) q.push(i, size_t(40) << 20);
  });
  producer.join();
  EXPECT_LE(q.bytes(), budget);
  EXPECT_EQ(q.dropped(), 19u);
}

}  // namespace
}  // namespace e2dc
