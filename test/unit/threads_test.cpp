// Tests of the core's thread switch: auto means the machine's cores, and a ScopedThreads sets the
// count for its own thread only, restoring the outer one when it ends (nested too).
#include "e2dc/util/threads.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <thread>

namespace e2dc {
namespace {

class ThreadsTest : public ::testing::Test {
 protected:
  void TearDown() override { setThreads(1); }
};

TEST_F(ThreadsTest, AutoIsTheMachinesCores) {
  EXPECT_GE(hardwareThreads(), 1);
  setThreads(0);
  EXPECT_EQ(threads(), hardwareThreads());
  setThreads(-4);
  EXPECT_EQ(threads(), hardwareThreads());
  setThreads(3);
  EXPECT_EQ(threads(), 3);
  EXPECT_EQ(omp_get_max_threads(), 3);
}

TEST_F(ThreadsTest, AScopeSetsItsOwnThreadsCountAndRestoresTheOuterOne) {
  setThreads(4);
  {
    ScopedThreads two(2);
    EXPECT_EQ(threads(), 2);
    EXPECT_EQ(omp_get_max_threads(), 2);
    {
      ScopedThreads none(0);  // at least one
      EXPECT_EQ(threads(), 1);
    }
    EXPECT_EQ(threads(), 2);
    int other = 0;
    std::thread t([&] { other = threads(); });
    t.join();
    EXPECT_EQ(other, 4) << "another thread sees the core's count";
  }
  EXPECT_EQ(threads(), 4);
  EXPECT_EQ(omp_get_max_threads(), 4);
}

}  // namespace
}  // namespace e2dc
