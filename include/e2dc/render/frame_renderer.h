// Pictures of a task, for videos (e2dc_record) and the simulator node: a width x height RGB frame
// of the task's current state. MuJoCo tasks are drawn by MuJoCo's own renderer offscreen on an
// OSMesa context, from the tracking camera Gymnasium uses for the task (tracking_camera.h); tasks
// whose scene (sim/scene.h) is made of polygons in the x-z plane (the Box2D walkers) are drawn in
// 2-D with cairo, in Gymnasium's look: a 600 x 400 viewport at 30 pixels per unit that scrolls
// with the first body (the hull), scaled to the frame (planar_renderer.h). Works without a
// display. A renderer belongs to one thread at a time; several may exist at once.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "e2dc/sim/task.h"

namespace e2dc {
namespace render {

struct RenderOptions {
  // MuJoCo tasks: the lights' shadows (MuJoCo's default, and Gymnasium's look). Without them a
  // frame takes about half the time in software OpenGL.
  bool shadows = true;
};

class FrameRenderer {
 public:
  virtual ~FrameRenderer() = default;

  // A renderer for frames of width x height (each 1 .. 8192) of this task, or null with *error
  // naming why: a task it cannot draw (neither a MuJoCo model nor a planar scene), a bad size, or
  // no GL context (OSMesa missing or failing, or offering too old an OpenGL for MuJoCo).
  static std::unique_ptr<FrameRenderer> create(const sim::Task& task, int width, int height,
                                               std::string* error,
                                               const RenderOptions& options = RenderOptions());

  int width() const { return width_; }
  int height() const { return height_; }

  // Draws the task's current state into rgb (width * height * 3 bytes, rows top-down, R G B).
  // `task` must be the task (or one of the same model) the renderer was made for; false with
  // *error otherwise. Allocates nothing after the first frame, except when the scene's layout
  // changes (a walker's episode with new terrain).
  virtual bool render(sim::Task& task, uint8_t* rgb, std::string* error) = 0;

  // Where a world point (metres; Box2D units as (x, 0, y) for the walkers) appears in the last
  // frame rendered: column *x and row *y in pixels from the top left (may lie outside the frame).
  // False before the first frame, or for a point behind the camera.
  virtual bool project(const double world[3], double* x, double* y) const = 0;

 protected:
  FrameRenderer(int width, int height) : width_(width), height_(height) {}

 private:
  int width_, height_;
};

}  // namespace render
}  // namespace e2dc
