#include "e2dc/render/tracking_camera.h"

#include <algorithm>

namespace e2dc {
namespace render {

TrackingCamera trackingCamera(const std::string& taskName, const mjModel* m) {
  TrackingCamera c;
  c.elevation = m->vis.global.elevation;
  c.azimuth = m->vis.global.azimuth;
  c.distance = 1.5 * m->stat.extent;
  auto set = [&c](int body, double distance, double lookatZ, double elevation) {
    c.body = body;
    c.distance = distance;
    c.lookat[2] = lookatZ;
    c.haveLookat = true;
    c.elevation = elevation;
  };
  if (taskName == "hopper") {
    set(2, 3.0, 1.15, -20);
  } else if (taskName == "walker2d") {
    set(2, 4.0, 1.15, -20);
  } else if (taskName == "humanoid") {
    set(1, 4.0, 2.0, -20);
  } else if (taskName == "humanoidstandup") {
    set(1, 4.0, 0.8925, -20);
  } else if (taskName == "halfcheetah" || taskName == "ant" || taskName == "ant_contact") {
    c.distance = 4.0;
  } else if (taskName == "cartpole") {
    c.body = 0;
    c.distance = 2.04;
  }
  c.body = std::max(0, std::min(c.body, m->nbody - 1));
  return c;
}

}  // namespace render
}  // namespace e2dc
