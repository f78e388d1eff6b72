// scripts/test_summary.py, which makes `make test`'s last line: its rules on written JUnit files
// (a failing setUpClass that rosunit writes outside any test case counts as failed).
#include <gtest/gtest.h>

#include <string>

#include "run_command.h"

namespace {

TEST(TestSummary, SelfTest) {
  const auto r = e2dc::testing::runCommand(std::string("/usr/bin/python3 ") + E2DC_SOURCE_DIR +
                                           "/scripts/test_summary.py --self-test");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(e2dc::testing::contains(r.output, "FAIL")) << r.output;
  EXPECT_TRUE(e2dc::testing::contains(r.output, "ok  : the setUpClass error is named")) << r.output;
}

}  // namespace
