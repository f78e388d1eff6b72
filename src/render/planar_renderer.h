// FrameRenderer for a scene of polygons in the world's x-z plane (the Box2D walkers, whose body
// at Box2D (x, y) is at world (x, 0, y)), drawn with cairo in Gymnasium's BipedalWalker look: sky
// (215, 215, 255), a 600 x 400 pixel viewport at 30 pixels per unit whose left edge is 4 units
// (a fifth of the viewport) behind the first body of the scene, the world's shapes (terrain)
// first, then the bodies from the farthest (largest world y) to the nearest, each filled in its
// colour (the bodies with a darker outline). A frame of another size is the same view scaled by
// min(width / 600, height / 400); the rest of the frame shows more of the world to the right and
// above. Gymnasium's clouds, flag and animated lidar ray are not drawn.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cairo_frame.h"
#include "e2dc/render/frame_renderer.h"
#include "e2dc/sim/scene.h"

namespace e2dc {
namespace render {

class PlanarRenderer : public FrameRenderer {
 public:
  static constexpr double kViewportWidth = 600, kViewportHeight = 400, kScale = 30;
  static constexpr double kSky[3] = {215, 215, 255};

  // Whether every shape of the layout is a polygon and it has a body to follow (else *why).
  static bool canDraw(const sim::SceneLayout& layout, std::string* why);
  static std::unique_ptr<FrameRenderer> create(const sim::Task& task, int width, int height,
                                               std::string* error);

  bool render(sim::Task& task, uint8_t* rgb, std::string* error) override;
  bool project(const double world[3], double* x, double* y) const override;

 private:
  PlanarRenderer(int width, int height);
  bool refreshLayout(const sim::Task& task, std::string* error);
  // Fills the polygon and strokes its outline in its colour times `outline`.
  void drawShape(const sim::SceneShape& shape, const sim::Pose& pose, double outline);

  std::string taskName_;
  CairoFrame frame_;
  sim::SceneLayout layout_;
  uint64_t version_ = 0;
  std::vector<sim::Pose> poses_;
  std::vector<int> order_;  // body shapes, farthest first
  double pixelsPerUnit_, scroll_ = 0;
  bool haveFrame_ = false;
};

}  // namespace render
}  // namespace e2dc
