// Tests of the per-thread time split: nothing counted while off, products counted under the stage
// around them, nested stages restoring the outer one, and each thread with its own split.
#include "e2dc/util/time_split.h"

#include <gtest/gtest.h>

#include <thread>

namespace e2dc {
namespace {

class TimeSplitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    timeSplit().reset();
    timeSplit().enabled = false;
    timeSplit().stage = 0;
  }
  void TearDown() override { SetUp(); }
};

TEST_F(TimeSplitTest, NothingIsCountedWhileOff) {
  {
    StageTimer stage(2);
    ProductTimer product;
    EXPECT_EQ(timeSplit().stage, 0);
  }
  for (int i = 0; i < TimeSplit::kMaxStages; ++i) {
    EXPECT_EQ(timeSplit().stageSeconds[i], 0.0);
    EXPECT_EQ(timeSplit().productCalls[i], 0);
  }
}

TEST_F(TimeSplitTest, ProductsCountUnderTheStageAroundThem) {
  TimeSplit& s = timeSplit();
  s.enabled = true;
  {
    StageTimer outer(1);
    { ProductTimer product; }
    {
      StageTimer inner(3);
      EXPECT_EQ(s.stage, 3);
      { ProductTimer product; }
      { ProductTimer product; }
      { ProductTimer notCounted(false); }
    }
    EXPECT_EQ(s.stage, 1) << "the inner stage gives the outer one back";
    { ProductTimer product; }
  }
  EXPECT_EQ(s.stage, 0);
  EXPECT_EQ(s.productCalls[1], 2);
  EXPECT_EQ(s.productCalls[3], 2);
  EXPECT_EQ(s.productCalls[0], 0);
  // A product's time lies inside its stage's, and the inner stage's inside the outer one's.
  EXPECT_GT(s.stageSeconds[1], 0.0);
  EXPECT_LE(s.productSeconds[3], s.stageSeconds[3]);
  EXPECT_LE(s.stageSeconds[3], s.stageSeconds[1]);
  s.reset();
  EXPECT_EQ(s.productCalls[1], 0);
  EXPECT_EQ(s.stageSeconds[1], 0.0);
  EXPECT_TRUE(s.enabled) << "reset clears the counts, not the switch";
}

TEST_F(TimeSplitTest, EachThreadHasItsOwnSplit) {
  timeSplit().enabled = true;
  long otherCalls = -1;
  bool otherEnabled = true;
  std::thread other([&] {
    otherEnabled = timeSplit().enabled;
    timeSplit().enabled = true;
    { ProductTimer product; }
    otherCalls = timeSplit().productCalls[0];
  });
  other.join();
  EXPECT_FALSE(otherEnabled);
  EXPECT_EQ(otherCalls, 1);
  EXPECT_EQ(timeSplit().productCalls[0], 0);
}

}  // namespace
}  // namespace e2dc
