// Gym's Humanoid-v4 on models/humanoid.xml. Observation (376): qpos[2:] (22), qvel (23),
// cinert (14 bodies, world included, x 10), cvel (14 x 6), qfrc_actuator (23), cfrc_ext (14 x 6).
// Reward 1.25 * v_x + 5 - 0.1 * sum(ctrl^2), v_x of the centre of mass (mass-weighted xipos of all
// bodies); ctrl is the action scaled to +-0.4. Healthy (strict): 1.0 < qpos[2] < 2.0; the episode
// terminates when unhealthy. Reset: qpos0 and qvel each + U(-0.01, 0.01).
#pragma once

#include "e2dc/sim/locomotion_task.h"

namespace e2dc {
namespace sim {

// The humanoid observation, shared with the stand-up task. Offsets of its blocks:
struct HumanoidObsLayout {
  static constexpr int kBodies = 14;
  static constexpr int kQpos = 0;                        // qpos[2:], 22
  static constexpr int kQvel = kQpos + 22;               // qvel, 23
  static constexpr int kCinert = kQvel + 23;             // cinert, 14 x 10
  static constexpr int kCvel = kCinert + 10 * kBodies;   // cvel, 14 x 6
  static constexpr int kActuator = kCvel + 6 * kBodies;  // qfrc_actuator, 23
  static constexpr int kCfrcExt = kActuator + 23;        // cfrc_ext, 14 x 6
  static constexpr int kSize = kCfrcExt + 6 * kBodies;   // 376
};

// Writes the 376 values above for a model with nq 24, nv 23 and 14 bodies.
void writeHumanoidObservation(const mjModel* m, const mjData* d, double* obs);

class HumanoidTask : public LocomotionTask {
 public:
  static constexpr double kForwardWeight = 1.25;
  static constexpr double kHealthyReward = 5.0;
  static constexpr double kControlWeight = 0.1;
  static constexpr double kMinHeight = 1.0;
  static constexpr double kMaxHeight = 2.0;
  static constexpr double kResetNoise = 0.01;

  // Returns null and fills *error if the model does not have the humanoid's joints/actuators.
  static std::unique_ptr<HumanoidTask> create(MjModelPtr model, std::string* error);

  bool isHealthy() const override;
  // The centre of mass's x, from xipos as MuJoCo left it after the last step.
  double forwardPosition() const override;
  void observe(double* obs) const override { writeHumanoidObservation(model(), data(), obs); }

 protected:
  using LocomotionTask::LocomotionTask;

 private:
  double totalMass_ = 0.0;
};

}  // namespace sim
}  // namespace e2dc
