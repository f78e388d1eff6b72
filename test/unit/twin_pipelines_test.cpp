// The twin critics' scheduling (rl/twin_pipelines.h): in order unless asked and on two threads,
// else one twin per thread with one-thread work each; an exception propagates (side by side once
// both ran); the second thread's product time merged into the caller's stage as the mean of the
// two pipelines'.
#include "e2dc/rl/twin_pipelines.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

#include "e2dc/util/threads.h"
#include "e2dc/util/time_split.h"

namespace e2dc {
namespace rl {
namespace {

TEST(TwinPipelines, InOrderOnTheCallersThreadUnlessSideBySide) {
  ScopedThreads two(2);
  std::vector<int> order;
  std::vector<std::thread::id> where;
  forTwins(false, [&](int c) {
    order.push_back(c);
    where.push_back(std::this_thread::get_id());
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1}));
  EXPECT_EQ(where, (std::vector<std::thread::id>(2, std::this_thread::get_id())));
  ScopedThreads one(1);
  order.clear();
  forTwins(true, [&](int c) { order.push_back(c); });
  EXPECT_EQ(order, (std::vector<int>{0, 1})) << "one thread: in order";
}

TEST(TwinPipelines, SideBySideEachTwinHasAThreadOfItsOwnWithOneThreadWork) {
  ScopedThreads two(2);
  std::thread::id where[2];
  int inner[2] = {0, 0};
  forTwins(true, [&](int c) {
    where[c] = std::this_thread::get_id();
    inner[c] = threads();
  });
  EXPECT_NE(where[0], where[1]);
  EXPECT_EQ(inner[0], 1);
  EXPECT_EQ(inner[1], 1);
  EXPECT_EQ(threads(), 2) << "the caller's count is back";
}

TEST(TwinPipelines, AnExceptionPropagatesSideBySideOnceBothTwinsRan) {
  for (bool sideBySide : {false, true}) {
    ScopedThreads two(2);
    bool ran[2] = {false, false};
    EXPECT_THROW(forTwins(sideBySide,
                          [&](int c) {
                            ran[c] = true;
                            if (c == 0) throw std::runtime_error("twin 0");
                          }),
                 std::runtime_error);
    EXPECT_TRUE(ran[0]);
    EXPECT_EQ(ran[1], sideBySide) << "in order, twin 0's exception ends it at once";
  }
}

TEST(TwinPipelines, TheSecondPipelinesProductTimeIsMergedAsTheMean) {
  ScopedThreads two(2);
  TimeSplit& split = timeSplit();
  split.reset();
  split.enabled = true;
  split.stage = 3;
  split.productSeconds[3] = 10;
  split.productCalls[3] = 5;
  // Each pipeline books its products on its own thread's split.
  forTwins(true, [&](int c) {
    TimeSplit& mine = timeSplit();
    mine.productSeconds[mine.stage] += c == 0 ? 2.0 : 4.0;
    mine.productCalls[mine.stage] += c == 0 ? 1 : 2;
  });
  EXPECT_DOUBLE_EQ(split.productSeconds[3], 10 + (2.0 + 4.0) / 2);
  EXPECT_EQ(split.productCalls[3], 5 + 1 + 2);
  split.reset();
  split.enabled = false;
}

}  // namespace
}  // namespace rl
}  // namespace e2dc
