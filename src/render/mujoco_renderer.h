// FrameRenderer for MuJoCo tasks: MuJoCo's renderer into its offscreen framebuffer on an OSMesa
// context of the renderer's own, from the task's tracking camera (tracking_camera.h).
#pragma once

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

#include "e2dc/render/frame_renderer.h"
#include "e2dc/render/tracking_camera.h"
#include "e2dc/sim/mujoco_task.h"

namespace e2dc {
namespace render {

class MujocoRenderer : public FrameRenderer {
 public:
  // MuJoCo's renderer needs OpenGL 1.5 and framebuffer objects; an older context is refused
  // here, since MuJoCo would end the process.
  static std::unique_ptr<FrameRenderer> create(const sim::MujocoTask& task, int width, int height,
                                               const RenderOptions& options, std::string* error);
  ~MujocoRenderer() override;

  bool render(sim::Task& task, uint8_t* rgb, std::string* error) override;
  bool project(const double world[3], double* x, double* y) const override;

 private:
  MujocoRenderer(int width, int height) : FrameRenderer(width, height) {}
  bool makeCurrent(std::string* error);

  std::string taskName_;
  sim::MjModelPtr glModel_;  // the task's model with an offscreen buffer of the frame's size
  OSMesaContext gl_ = nullptr;
  std::vector<uint8_t> glBuffer_;  // the context's own framebuffer (MuJoCo draws offscreen)
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption option_;
  mjrContext context_;
  bool haveScene_ = false, haveContext_ = false, haveFrame_ = false;
  TrackingCamera tracking_;
  int lastStep_ = -1;
  mjvGLCamera view_;           // the last frame's camera, for project()
  std::vector<uint8_t> rows_;  // the frame as read, bottom-up
};

}  // namespace render
}  // namespace e2dc
