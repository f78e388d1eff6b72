// The cart-pole of Gym's InvertedPendulum-v4: a pole hinged on a cart on a rail. Observation
// [cart position, pole angle, cart velocity, pole angular velocity]; one action pushing the cart;
// reward 1 per step (the one reward term, healthy); terminates when the state is not finite or
// |angle| > 0.2.
#pragma once

#include "e2dc/sim/mujoco_task.h"

namespace e2dc {
namespace sim {

class CartPoleTask : public MujocoTask {
 public:
  static constexpr double kMaxAngle = 0.2;
  static constexpr double kResetNoise = 0.01;

  // Returns null and fills *error if the model does not have the cart-pole's joints/actuator.
  static std::unique_ptr<CartPoleTask> create(MjModelPtr model, std::string* error);

  void observe(double* obs) const override;

 protected:
  using MujocoTask::MujocoTask;
  void applyResetNoise(Rng& rng) override;
  void evaluate(const double* ctrl, StepResult* result) override;
};

}  // namespace sim
}  // namespace e2dc
