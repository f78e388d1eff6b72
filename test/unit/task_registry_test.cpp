// The open task registry: the core's tasks registered as any other, the sizes it declares are the
// sizes of the tasks it makes, a registration or a made task that breaks its promises is refused
// by name, and libraries register tasks when loaded (the downstream example's, built here as
// E2DC_DOWNSTREAM_TASKS) or are refused with the reason.
#include "e2dc/sim/task_registry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace e2dc {
namespace sim {
namespace {

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A task of the given spec that stands still; the registry tests only make and check it.
class StillTask : public Task {
 public:
  explicit StillTask(TaskSpec spec) : spec_(std::move(spec)) {}
  const TaskSpec& spec() const override { return spec_; }
  void reset(Rng&, double* obs) override { std::fill(obs, obs + spec_.obsDim, 0.0); }
  bool step(const double* action, int actDim, double* obs, StepResult* result,
            std::string* error) override {
    if (!checkAction(spec_, action, actDim, error)) return false;
    *result = StepResult();
    reset(rng_, obs);
    return true;
  }
  void observe(double* obs) const override { std::fill(obs, obs + spec_.obsDim, 0.0); }
  int episodeStep() const override { return 0; }
  std::vector<double> getState() const override { return {}; }
  bool setState(const std::vector<double>&, std::string*) override { return true; }

 private:
  TaskSpec spec_;
  Rng rng_{0};
};

TaskSpec stillSpec(const std::string& name) {
  TaskSpec s;
  s.name = name;
  s.obsDim = 2;
  s.actDim = 1;
  s.dt = 0.1;
  s.maxSteps = 10;
  s.rewardTerms = {"nothing"};
  return s;
}

TaskFactory makes(TaskSpec spec) {
  return [spec](const std::string&, std::string*) -> std::unique_ptr<Task> {
    return std::make_unique<StillTask>(spec);
  };
}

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

TEST(TaskRegistry, TheCoreTasksComeFirstBuiltInWithTheirModels) {
  // The MuJoCo tasks read an MJCF file, the Box2D ones none.
  const std::vector<std::pair<std::string, bool>> core = {{"cartpole", true},
                                                          {"halfcheetah", true},
                                                          {"hopper", true},
                                                          {"walker2d", true},
                                                          {"ant", true},
                                                          {"ant_contact", true},
                                                          {"humanoid", true},
                                                          {"humanoidstandup", true},
                                                          {"swimmer", true},
                                                          {"bipedal_walker", false},
                                                          {"bipedal_walker_hardcore", false}};
  const std::vector<TaskInfo> tasks = registeredTasks();
  ASSERT_GE(tasks.size(), core.size());
  for (size_t i = 0; i < core.size(); ++i) {
    const std::string& name = core[i].first;
    SCOPED_TRACE(name);
    EXPECT_EQ(tasks[i].name, name);
    EXPECT_EQ(taskOrigin(name), "built in");
    EXPECT_FALSE(tasks[i].summary.empty());
    EXPECT_EQ(tasks[i].modelFile.empty(), !core[i].second);
    EXPECT_EQ(defaultModelPath(name),
              core[i].second ? modelDirectory() + "/" + tasks[i].modelFile : "");
  }
  EXPECT_EQ(defaultModelPath("ant_contact"), modelDirectory() + "/ant.xml");
}

TEST(TaskRegistry, AnUnknownTaskIsRefusedWithTheKnownOnes) {
  int obs = -1, act = -1;
  EXPECT_FALSE(taskDims("pendulum_on_a_stick", &obs, &act));
  EXPECT_EQ(obs, -1);
  EXPECT_EQ(taskOrigin("pendulum_on_a_stick"), "");
  EXPECT_EQ(defaultModelPath("pendulum_on_a_stick"), "");
  std::string error;
  EXPECT_FALSE(makeTask("pendulum_on_a_stick", "", &error));
  EXPECT_TRUE(contains(error, "unknown task 'pendulum_on_a_stick'")) << error;
  EXPECT_TRUE(contains(error, "hopper, walker2d")) << error;
  EXPECT_TRUE(contains(error, "task_library")) << error;
}

TEST(TaskRegistry, RefusesBadRegistrationsNamingThem) {
  const TaskSpec spec = stillSpec("registry_test_bad");
  std::string error;
  EXPECT_FALSE(registerTask({"", 2, 1, "", ""}, makes(spec), &error));
  EXPECT_TRUE(contains(error, "letters, digits")) << error;
  EXPECT_FALSE(registerTask({"two words", 2, 1, "", ""}, makes(spec), &error));
  EXPECT_TRUE(contains(error, "'two words'")) << error;
  EXPECT_FALSE(registerTask({"registry_test_bad", 0, 1, "", ""}, makes(spec), &error));
  EXPECT_TRUE(contains(error, "obs_dim 0")) << error;
  EXPECT_FALSE(registerTask({"registry_test_bad", 2, -1, "", ""}, makes(spec), &error));
  EXPECT_TRUE(contains(error, "act_dim -1")) << error;
  EXPECT_FALSE(registerTask({"registry_test_bad", 2, 1, "", ""}, TaskFactory(), &error));
  EXPECT_TRUE(contains(error, "no factory")) << error;
  EXPECT_FALSE(registerTask({"hopper", 2, 1, "", ""}, makes(spec), &error));
  EXPECT_TRUE(contains(error, "'hopper'") && contains(error, "taken (built in)")) << error;
  EXPECT_FALSE(findTask("registry_test_bad", nullptr));
}

TEST(TaskRegistry, MakesARegisteredTaskAndRefusesAModelForOneWithoutModels) {
  std::string error;
  ASSERT_TRUE(registerTask({"registry_test_still", 2, 1, "", "stands still"},
                           makes(stillSpec("registry_test_still")), &error))
      << error;
  TaskInfo info;
  ASSERT_TRUE(findTask("registry_test_still", &info));
  EXPECT_EQ(info.summary, "stands still");
  EXPECT_EQ(taskOrigin("registry_test_still"), "built in");
  EXPECT_EQ(defaultModelPath("registry_test_still"), "");
  auto task = makeTask("registry_test_still", "", &error);
  ASSERT_TRUE(task) << error;
  EXPECT_EQ(task->spec().obsDim, 2);
  // The default pose, for a task without a body.
  double pos[3] = {1, 1, 1}, quat[4] = {0, 0, 0, 0};
  task->rootPose(pos, quat);
  EXPECT_EQ(pos[0], 0.0);
  EXPECT_EQ(quat[0], 1.0);
  EXPECT_TRUE(task->details().empty());
  EXPECT_FALSE(makeTask("registry_test_still", "/tmp/model.xml", &error));
  EXPECT_TRUE(contains(error, "reads no model file") && contains(error, "/tmp/model.xml")) << error;
}

TEST(TaskRegistry, RefusesATaskThatBreaksTheRegistrationsPromises) {
  struct Case {
    const char* name;
    void (*breakIt)(TaskSpec*);
    const char* why;
  };
  const Case cases[] = {
      {"registry_test_renamed", [](TaskSpec* s) { s->name = "other"; }, "named 'other'"},
      {"registry_test_wider", [](TaskSpec* s) { s->obsDim = 3; }, "obs_dim 3"},
      {"registry_test_no_dt", [](TaskSpec* s) { s->dt = 0.0; }, "dt is 0"},
      {"registry_test_no_limit", [](TaskSpec* s) { s->maxSteps = 0; }, "maxSteps is 0"},
      {"registry_test_terms", [](TaskSpec* s) { s->rewardTerms.assign(kMaxRewardTerms + 1, "t"); },
       "9 reward terms"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    TaskSpec spec = stillSpec(c.name);
    c.breakIt(&spec);
    std::string error;
    ASSERT_TRUE(registerTask({c.name, 2, 1, "", ""}, makes(spec), &error)) << error;
    EXPECT_FALSE(makeTask(c.name, "", &error));
    EXPECT_TRUE(contains(error, std::string("task '") + c.name + "' (built in) is broken"))
        << error;
    EXPECT_TRUE(contains(error, c.why)) << error;
  }
  // A factory's own refusal reaches the caller as it is.
  std::string error;
  ASSERT_TRUE(registerTask(
      {"registry_test_failing", 2, 1, "", ""},
      [](const std::string&, std::string* why) -> std::unique_ptr<Task> {
        *why = "the simulator is not installed";
        return nullptr;
      },
      &error));
  EXPECT_FALSE(makeTask("registry_test_failing", "", &error));
  EXPECT_EQ(error, "the simulator is not installed");
}

TEST(TaskRegistry, ALibraryRegistersItsTasksOnce) {
  const std::string library = E2DC_DOWNSTREAM_TASKS;
  std::string error;
  ASSERT_TRUE(loadTaskLibraries(library, &error)) << error;
  // Again, in a list with empty entries and the same library under its canonical name.
  const std::string canonical = std::filesystem::canonical(library).string();
  ASSERT_TRUE(loadTaskLibraries(":" + library + "::" + canonical, &error)) << error;
  const std::vector<std::string> names = taskNames();
  EXPECT_EQ(std::count(names.begin(), names.end(), "double_integrator"), 1);
  EXPECT_EQ(taskOrigin("double_integrator"), canonical);
  int obs = 0, act = 0;
  ASSERT_TRUE(taskDims("double_integrator", &obs, &act));
  EXPECT_EQ(obs, 3);
  EXPECT_EQ(act, 1);

  auto task = makeTask("double_integrator", "", &error);
  ASSERT_TRUE(task) << error;
  EXPECT_EQ(task->spec().rewardTerms, (std::vector<std::string>{"closeness", "effort"}));
  Rng rng(4);
  std::vector<double> obsV(3);
  task->reset(rng, obsV.data());
  StepResult r;
  const double push = 0.5;
  ASSERT_TRUE(task->step(&push, 1, obsV.data(), &r, &error)) << error;
  EXPECT_EQ(r.reward, r.terms[0] + r.terms[1]);
  EXPECT_DOUBLE_EQ(r.terms[1], -0.1 * 0.25);
  EXPECT_FALSE(task->step(&push, 2, obsV.data(), &r, &error));
  EXPECT_TRUE(contains(error, "task 'double_integrator' takes 1")) << error;
}

TEST(TaskRegistry, RefusesLibrariesThatCannotRegisterNamingThem) {
  std::string error;
  EXPECT_FALSE(loadTaskLibraries("/nonexistent/libtasks.so", &error));
  EXPECT_TRUE(contains(error, "task library '/nonexistent/libtasks.so'")) << error;
  // A bare file name is looked for as dlopen looks (LD_LIBRARY_PATH, the system's folders).
  EXPECT_FALSE(loadTaskLibraries("libe2dc_no_such_tasks.so", &error));
  EXPECT_TRUE(contains(error, "task library 'libe2dc_no_such_tasks.so'") &&
              contains(error, "cannot open shared object file"))
      << error;

  const std::string text = ::testing::TempDir() + "/e2dc_registry_test_not_a_library.so";
  std::ofstream(text) << "not an ELF file\n";
  EXPECT_FALSE(loadTaskLibraries(text, &error));
  EXPECT_TRUE(contains(error, text)) << error;
  std::filesystem::remove(text);

  EXPECT_FALSE(loadTaskLibraries(E2DC_EMPTY_TASK_LIBRARY, &error));
  EXPECT_TRUE(contains(error, "registers no task")) << error;

  EXPECT_FALSE(loadTaskLibraries(E2DC_TAKEN_TASK_LIBRARY, &error));
  EXPECT_TRUE(contains(error, "cannot register task 'hopper'")) << error;
  EXPECT_TRUE(contains(error, "libe2dc_test_taken_task_library")) << error;
  // The core's hopper is the one that stays.
  EXPECT_EQ(taskOrigin("hopper"), "built in");
  auto hopper = makeTask("hopper", "", &error);
  ASSERT_TRUE(hopper) << error;
  EXPECT_EQ(hopper->spec().obsDim, 11);
}

TEST(TaskRegistry, ChecksActionsBySizeAndFiniteness) {
  const TaskSpec spec = stillSpec("checked");
  std::string error;
  const double ok[1] = {0.5}, two[2] = {0, 0}, inf[1] = {INFINITY};
  EXPECT_TRUE(checkAction(spec, ok, 1, &error));
  EXPECT_FALSE(checkAction(spec, two, 2, &error));
  EXPECT_EQ(error, "action has 2 values, task 'checked' takes 1");
  EXPECT_FALSE(checkAction(spec, inf, 1, &error));
  EXPECT_EQ(error, "action[0] is inf (not finite)");
  EXPECT_EQ(rewardTermIndex(spec, "nothing"), 0);
  EXPECT_EQ(rewardTermIndex(spec, "forward"), -1);
}

}  // namespace
}  // namespace sim
}  // namespace e2dc
