// Tests of the task a program's settings name: the sizes known without building it, the sizes of
// the task built with its model, and the refusals that name the task and the keys to set.
#include "e2dc/train/task_factory.h"

#include <gtest/gtest.h>

#include <string>

namespace e2dc {
namespace train {
namespace {

TaskSettings taskOf(const std::string& name, const std::string& model = "", int obs = 0,
                    int act = 0) {
  TaskSettings t;
  t.task = name;
  t.model = model;
  t.obsDim = obs;
  t.actDim = act;
  return t;
}

std::string hopperModel() {
  return std::string(E2DC_SOURCE_DIR) + "/models/hopper.xml";
}

TEST(TaskFactory, KnownSizesComeFromTheKeysOrTheRegistry) {
  int obs = -1, act = -1;
  knownTaskSizes(taskOf("humanoid"), &obs, &act);
  EXPECT_EQ(obs, 376);
  EXPECT_EQ(act, 17);
  knownTaskSizes(taskOf("hopper", "", 5, 2), &obs, &act);  // the keys win
  EXPECT_EQ(obs, 5);
  EXPECT_EQ(act, 2);
  knownTaskSizes(taskOf("hopper", hopperModel()), &obs, &act);  // a model: only loading tells
  EXPECT_EQ(obs, 0);
  EXPECT_EQ(act, 0);
  knownTaskSizes(taskOf("pendulum"), &obs, &act);  // not registered
  EXPECT_EQ(obs, 0);
  EXPECT_EQ(act, 0);
}

// What knownTaskSizes gave, else the task built with its model; a task the core does not know is
// refused, naming the keys that give a simulator's own sizes.
TEST(TaskFactory, ResolveSizesLoadsTheModelOrNamesTheKeys) {
  std::string error;
  int obs = 0, act = 0;
  const TaskSettings model = taskOf("hopper", hopperModel());
  ASSERT_TRUE(resolveTaskSizes(model, &obs, &act, &error)) << error;
  EXPECT_EQ(obs, 11);
  EXPECT_EQ(act, 3);
  obs = act = 0;
  EXPECT_FALSE(resolveTaskSizes(taskOf("hopper", "/nonexistent/x.xml"), &obs, &act, &error));
  EXPECT_NE(error.find("task = 'hopper': "), std::string::npos) << error;
  EXPECT_FALSE(resolveTaskSizes(taskOf("pendulum"), &obs, &act, &error));
  EXPECT_NE(error.find("task = 'pendulum'"), std::string::npos) << error;
  EXPECT_NE(error.find("set obs_dim and act_dim for a simulator outside the core"),
            std::string::npos)
      << error;
  obs = 3, act = 1;  // known already: nothing is built
  ASSERT_TRUE(resolveTaskSizes(taskOf("pendulum"), &obs, &act, &error)) << error;
  EXPECT_EQ(obs, 3);
  EXPECT_EQ(act, 1);
}

TEST(TaskFactory, MakeTaskBuildsTheNamedTaskOrSaysWhichStepFailed) {
  std::string error;
  auto task = makeTask(taskOf("hopper", hopperModel()), &error);
  ASSERT_TRUE(task) << error;
  EXPECT_EQ(task->spec().obsDim, 11);
  TaskSettings withLibrary = taskOf("cartpole");
  withLibrary.library = "/nonexistent/libtasks.so";
  EXPECT_FALSE(makeTask(withLibrary, &error));
  EXPECT_NE(error.find("/nonexistent/libtasks.so"), std::string::npos) << error;
  EXPECT_FALSE(makeTask(taskOf("pendulum"), &error));
  EXPECT_NE(error.find("pendulum"), std::string::npos) << error;
}

}  // namespace
}  // namespace train
}  // namespace e2dc
