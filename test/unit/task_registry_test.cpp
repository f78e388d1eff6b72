// The registry's declared sizes are the sizes of the tasks it builds.
#include <gtest/gtest.h>

#include "e2dc/sim/task.h"

namespace e2dc {
namespace sim {
namespace {

TEST(TaskRegistry, DeclaredDimsMatchTheLoadedModels) {
  for (const std::string& name : taskNames()) {
    SCOPED_TRACE(name);
    int obs = 0, act = 0;
    ASSERT_TRUE(taskDims(name, &obs, &act));
    std::string error;
    auto task = makeTask(name, "", &error);
    ASSERT_TRUE(task) << error;
    EXPECT_EQ(obs, task->spec().obsDim);
    EXPECT_EQ(act, task->spec().actDim);
  }
}

TEST(TaskRegistry, UnknownTaskHasNoDims) {
  int obs = -1, act = -1;
  EXPECT_FALSE(taskDims("pendulum_on_a_stick", &obs, &act));
  EXPECT_EQ(obs, -1);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
