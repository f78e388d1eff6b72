// Gym's Ant-v4 on models/ant.xml: observation qpos[2:] (13) + qvel (14) = 27; with contact forces
// it adds clip(cfrc_ext, -1, 1) of all 14 bodies (world included) x 6 = 111. Reward
// v_x + 1 - 0.5 * sum(a^2) (- 5e-4 * sum(clipped cfrc_ext^2) with contact forces), v_x from the
// torso's xpos. Healthy: the state is finite and 0.2 <= qpos[2] <= 1.0 (non-strict); the episode
// terminates when unhealthy. Reset: qpos0 + U(-0.1, 0.1), qvel 0.1 * N(0, 1).
#pragma once

#include "e2dc/sim/locomotion_task.h"

namespace e2dc {
namespace sim {

class AntTask : public LocomotionTask {
 public:
  static constexpr double kForwardWeight = 1.0;
  static constexpr double kHealthyReward = 1.0;
  static constexpr double kControlWeight = 0.5;
  static constexpr double kContactWeight = 5e-4;
  static constexpr double kContactClip = 1.0;
  static constexpr double kMinHeight = 0.2;
  static constexpr double kMaxHeight = 1.0;
  static constexpr double kQposNoise = 0.1;
  static constexpr double kQvelNoise = 0.1;  // standard deviation
  static constexpr int kBodies = 14;         // cfrc_ext rows in the 111-value observation

  // contactForces selects the 111-value observation and the contact cost. Returns null and fills
  // *error if the model does not have the ant's joints/actuators (and 14 bodies when needed).
  static std::unique_ptr<AntTask> create(MjModelPtr model, bool contactForces, std::string* error);

  bool usesContactForces() const { return contactForces_; }
  bool isHealthy() const override;
  double forwardPosition() const override { return data()->xpos[3 * rootBody_]; }
  void observe(double* obs) const override;

 protected:
  AntTask(MujocoSpec spec, LocomotionConfig config, MjModelPtr model, bool contactForces,
          std::string* error);
  double contactCost() const override;

 private:
  bool contactForces_;
};

}  // namespace sim
}  // namespace e2dc
