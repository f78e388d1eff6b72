#include "e2dc/render/frame_renderer.h"

#include "e2dc/sim/mujoco_task.h"
#include "mujoco_renderer.h"
#include "planar_renderer.h"

namespace e2dc {
namespace render {

namespace {
constexpr int kMaxSide = 8192;
}

std::unique_ptr<FrameRenderer> FrameRenderer::create(const sim::Task& task, int width, int height,
                                                     std::string* error,
                                                     const RenderOptions& options) {
  const std::string& name = task.spec().name;
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide) {
    if (error)
      *error = "cannot render task '" + name + "' at " + std::to_string(width) + " x " +
               std::to_string(height) + ": width and height must be 1 .. " +
               std::to_string(kMaxSide);
    return nullptr;
  }
  if (const auto* mujoco = dynamic_cast<const sim::MujocoTask*>(&task))
    return MujocoRenderer::create(*mujoco, width, height, options, error);
  sim::SceneLayout layout;
  task.sceneLayout(&layout);
  std::string why;
  if (!PlanarRenderer::canDraw(layout, &why)) {
    if (error) *error = "cannot render task '" + name + "': it is not a MuJoCo task and " + why;
    return nullptr;
  }
  return PlanarRenderer::create(task, width, height, error);
}

}  // namespace render
}  // namespace e2dc
