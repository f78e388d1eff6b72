// The core's tasks, each registered by a TaskRegistrar as a task of another package registers
// itself (sim/task_registry.h): the MuJoCo tasks, then the Box2D ones. The order here is the order
// of e2dc_task_info --list.
#include "e2dc/sim/ant_task.h"
#include "e2dc/sim/bipedal_walker_task.h"
#include "e2dc/sim/cartpole_task.h"
#include "e2dc/sim/halfcheetah_task.h"
#include "e2dc/sim/hopper_task.h"
#include "e2dc/sim/humanoid_standup_task.h"
#include "e2dc/sim/humanoid_task.h"
#include "e2dc/sim/swimmer_task.h"
#include "e2dc/sim/task_registry.h"
#include "e2dc/sim/walker2d_task.h"

namespace e2dc {
namespace sim {

namespace {

template <class T>
TaskFactory factory() {
  return mujocoFactory([](MjModelPtr model, std::string* error) -> std::unique_ptr<Task> {
    return T::create(std::move(model), error);
  });
}

TaskFactory antFactory(bool contactForces) {
  return mujocoFactory(
      [contactForces](MjModelPtr model, std::string* error) -> std::unique_ptr<Task> {
        return AntTask::create(std::move(model), contactForces, error);
      });
}

TaskFactory bipedalFactory(bool hardcore) {
  return [hardcore](const std::string& /*modelPath*/, std::string*) -> std::unique_ptr<Task> {
    return std::make_unique<BipedalWalkerTask>(hardcore);
  };
}

// Sizes are those of the task with its own model (task_registry_test checks them against it).
const TaskRegistrar kTasks[] = {
    {{"cartpole", 4, 1, "cartpole.xml", "MuJoCo: Gym's InvertedPendulum-v4"},
     factory<CartPoleTask>()},
    {{"halfcheetah", 17, 6, "halfcheetah.xml", "MuJoCo: Gym's HalfCheetah-v4"},
     factory<HalfCheetahTask>()},
    {{"hopper", 11, 3, "hopper.xml", "MuJoCo: Gym's Hopper-v4"}, factory<HopperTask>()},
    {{"walker2d", 17, 6, "walker2d.xml", "MuJoCo: Gym's Walker2d-v4"}, factory<Walker2dTask>()},
    {{"ant", 27, 8, "ant.xml", "MuJoCo: Gym's Ant-v4 (27 values, no contact forces)"},
     antFactory(false)},
    {{"ant_contact", 111, 8, "ant.xml",
      "MuJoCo: Gym's Ant-v4 with the clipped contact forces observed and their cost"},
     antFactory(true)},
    {{"humanoid", 376, 17, "humanoid.xml", "MuJoCo: Gym's Humanoid-v4"}, factory<HumanoidTask>()},
    {{"humanoidstandup", 376, 17, "humanoidstandup.xml", "MuJoCo: Gym's HumanoidStandup-v4"},
     factory<HumanoidStandupTask>()},
    {{"swimmer", 8, 2, "swimmer.xml", "MuJoCo: Gym's Swimmer-v4"}, factory<SwimmerTask>()},
    // Box2D: no model file (the terrain is drawn from each episode's seed).
    {{"bipedal_walker", 24, 4, "", "Box2D: Gymnasium's BipedalWalker-v3"}, bipedalFactory(false)},
    {{"bipedal_walker_hardcore", 24, 4, "",
      "Box2D: Gymnasium's BipedalWalkerHardcore-v3 (stumps, pits, stairs)"},
     bipedalFactory(true)},
};

}  // namespace

int coreTaskCount() {
  return static_cast<int>(sizeof(kTasks) / sizeof(kTasks[0]));
}

}  // namespace sim
}  // namespace e2dc
