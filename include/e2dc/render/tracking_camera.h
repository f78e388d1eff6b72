// The camera Gymnasium renders a MuJoCo task from (its DEFAULT_CAMERA_CONFIG, the same in the
// v4 and v5 environments, Gymnasium at 3f0476a): a camera that tracks a body's subtree centre of
// mass at a distance, elevation and azimuth. Gymnasium's values per task:
//   hopper            body 2, distance 3, lookat (0, 0, 1.15), elevation -20
//   walker2d          body 2, distance 4, lookat (0, 0, 1.15), elevation -20
//   humanoid          body 1, distance 4, lookat (0, 0, 2), elevation -20
//   humanoidstandup   body 1, distance 4, lookat (0, 0, 0.8925), elevation -20
//   halfcheetah, ant  distance 4 (no body: e2dc tracks body 1, the root, so the robot stays in
//   view) cartpole          body 0, distance 2.04 (Gymnasium's InvertedPendulum) swimmer and
//   others: none (e2dc tracks body 1 at distance 1.5 x the model's extent)
// Unset values are MuJoCo's (the model's <visual><global> azimuth 90 and elevation -45: a view
// from -y, so the x-z plane of the planar robots faces the camera).
#pragma once

#include <string>

#include <mujoco/mujoco.h>

namespace e2dc {
namespace render {

struct TrackingCamera {
  int body = 1;                  // the tracked body (its subtree's centre of mass)
  double distance = 4;           // metres from lookat
  double elevation = -45;        // degrees (negative: from above)
  double azimuth = 90;           // degrees
  double lookat[3] = {0, 0, 0};  // where the camera looks at the first frame
  bool haveLookat = false;       // false: at the tracked body's centre of mass
};

// The camera for task `taskName` on model m (the body clamped to the model's bodies).
TrackingCamera trackingCamera(const std::string& taskName, const mjModel* m);

}  // namespace render
}  // namespace e2dc
