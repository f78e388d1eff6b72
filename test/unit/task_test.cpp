// Tests of what every task shares (sim/task.h): the action check each step makes first, and
// finding a reward term by name.
#include "e2dc/sim/task.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace e2dc {
namespace sim {
namespace {

TaskSpec spec() {
  TaskSpec s;
  s.name = "hopper";
  s.obsDim = 11;
  s.actDim = 2;
  s.rewardTerms = {"forward", "control", "healthy"};
  return s;
}

TEST(Task, CheckActionRefusesTheWrongSizeAndNonFiniteValues) {
  const double good[2] = {0.5, -3.0};  // outside [-1, 1] is clipped by the task, not refused
  std::string error;
  EXPECT_TRUE(checkAction(spec(), good, 2, &error)) << error;
  EXPECT_FALSE(checkAction(spec(), good, 3, &error));
  EXPECT_EQ(error, "action has 3 values, task 'hopper' takes 2");
  const double bad[2] = {0.1, NAN};
  EXPECT_FALSE(checkAction(spec(), bad, 2, &error));
  EXPECT_EQ(error, "action[1] is nan (not finite)");
  const double inf[2] = {-INFINITY, 0};
  EXPECT_FALSE(checkAction(spec(), inf, 2, nullptr));  // no message asked for
}

TEST(Task, RewardTermsByName) {
  EXPECT_EQ(rewardTermIndex(spec(), "forward"), 0);
  EXPECT_EQ(rewardTermIndex(spec(), "healthy"), 2);
  EXPECT_EQ(rewardTermIndex(spec(), "contact"), -1);
  EXPECT_EQ(rewardTermIndex(TaskSpec(), "forward"), -1);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
