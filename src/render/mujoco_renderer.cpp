#include "mujoco_renderer.h"

#include <GL/gl.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace e2dc {
namespace render {

namespace {

#ifndef GL_MAX_RENDERBUFFER_SIZE
#define GL_MAX_RENDERBUFFER_SIZE 0x84E8
#endif

// The scene's geom capacity: every model geom plus room for MuJoCo's decorations.
constexpr int kExtraGeoms = 100;

bool hasExtension(const char* all, const char* name) {
  if (!all) return false;
  const size_t n = std::strlen(name);
  for (const char* p = std::strstr(all, name); p; p = std::strstr(p + n, name)) {
    if ((p == all || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

}  // namespace

std::unique_ptr<FrameRenderer> MujocoRenderer::create(const sim::MujocoTask& task, int width,
                                                      int height, const RenderOptions& options,
                                                      std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = "cannot render task '" + task.spec().name + "': " + why;
    return nullptr;
  };
  std::unique_ptr<MujocoRenderer> r(new MujocoRenderer(width, height));
  r->taskName_ = task.spec().name;
  r->gl_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!r->gl_) return fail("no GL context: OSMesaCreateContextExt failed (is libOSMesa working?)");
  r->glBuffer_.assign(static_cast<size_t>(width) * height * 4, 0);
  std::string why;
  if (!r->makeCurrent(&why)) return fail(why);

  // MuJoCo's renderer ends the process on a context it cannot use: check what it needs first.
  const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  int major = 0, minor = 0;
  if (!version || std::sscanf(version, "%d.%d", &major, &minor) != 2)
    return fail("no GL context: the OSMesa context reports no OpenGL version");
  if (major < 1 || (major == 1 && minor < 5)) {
    return fail("no usable GL context: OSMesa offers OpenGL " + std::string(version) +
                ", MuJoCo's renderer needs 1.5 or higher (is MESA_GL_VERSION_OVERRIDE set?)");
  }
  const char* extensions = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));
  if (major < 3 && !hasExtension(extensions, "GL_ARB_framebuffer_object"))
    return fail("no usable GL context: OpenGL " + std::string(version) +
                " has no framebuffer objects (GL_ARB_framebuffer_object)");
  GLint maxBuffer = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxBuffer);
  if (width > maxBuffer || height > maxBuffer) {
    return fail("a frame of " + std::to_string(width) + " x " + std::to_string(height) +
                " is larger than this GL's largest buffer, " + std::to_string(maxBuffer));
  }

  // The offscreen buffer has the model's <visual><global offwidth offheight>: a copy of the model
  // with room for the frame, so the task's own model stays as it is.
  r->glModel_.reset(mj_copyModel(nullptr, task.model()));
  if (!r->glModel_) return fail("cannot copy the model");
  mjModel* m = r->glModel_.get();
  m->vis.global.offwidth = std::max(m->vis.global.offwidth, width);
  m->vis.global.offheight = std::max(m->vis.global.offheight, height);

  mjv_defaultOption(&r->option_);
  mjv_defaultScene(&r->scene_);
  mjv_makeScene(m, &r->scene_, m->ngeom + kExtraGeoms);
  r->haveScene_ = true;
  r->scene_.flags[mjRND_SHADOW] = options.shadows ? 1 : 0;
  mjr_defaultContext(&r->context_);
  mjr_makeContext(m, &r->context_, mjFONTSCALE_100);
  r->haveContext_ = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &r->context_);
  if (r->context_.currentBuffer != mjFB_OFFSCREEN)
    return fail("MuJoCo's offscreen framebuffer is not available on this GL context");

  r->tracking_ = trackingCamera(r->taskName_, m);
  mjv_defaultCamera(&r->camera_);
  r->camera_.type = mjCAMERA_TRACKING;
  r->camera_.trackbodyid = r->tracking_.body;
  r->camera_.distance = r->tracking_.distance;
  r->camera_.elevation = r->tracking_.elevation;
  r->camera_.azimuth = r->tracking_.azimuth;
  r->rows_.resize(static_cast<size_t>(width) * height * 3);
  return r;
}

MujocoRenderer::~MujocoRenderer() {
  if (gl_) {
    std::string ignored;
    makeCurrent(&ignored);
  }
  if (haveContext_) mjr_freeContext(&context_);
  if (haveScene_) mjv_freeScene(&scene_);
  if (gl_) OSMesaDestroyContext(gl_);
}

bool MujocoRenderer::makeCurrent(std::string* error) {
  if (OSMesaGetCurrentContext() == gl_) return true;
  if (!OSMesaMakeCurrent(gl_, glBuffer_.data(), GL_UNSIGNED_BYTE, width(), height())) {
    *error = "no GL context: OSMesaMakeCurrent failed for " + std::to_string(width()) + " x " +
             std::to_string(height());
    return false;
  }
  return true;
}

bool MujocoRenderer::render(sim::Task& task, uint8_t* rgb, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  auto* mt = dynamic_cast<sim::MujocoTask*>(&task);
  const mjModel* m = mt ? mt->model() : nullptr;
  const mjModel* own = glModel_.get();
  if (!m || m->nbody != own->nbody || m->ngeom != own->ngeom || m->nmesh != own->nmesh)
    return fail("renderer for task '" + taskName_ + "' given task '" + task.spec().name +
                "', which has another model");
  std::string why;
  if (!makeCurrent(&why)) return fail(why);

  // A new episode (or the first frame) starts the camera where Gymnasium's starts; then it
  // follows the body as MuJoCo's tracking camera does (a fifth of the way per frame).
  const int step = task.episodeStep();
  if (!haveFrame_ || step < lastStep_) {
    const mjtNum* com = mt->data()->subtree_com + 3 * tracking_.body;
    for (int i = 0; i < 3; ++i)
      camera_.lookat[i] = tracking_.haveLookat ? tracking_.lookat[i] : com[i];
  }
  lastStep_ = step;

  mjv_updateScene(m, mt->data(), &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  const mjrRect viewport = {0, 0, width(), height()};
  mjr_render(viewport, &scene_, &context_);
  mjr_readPixels(rows_.data(), nullptr, viewport, &context_);
  view_ = mjv_averageCamera(scene_.camera, scene_.camera + 1);
  haveFrame_ = true;
  // GL's rows come bottom-up.
  const size_t row = static_cast<size_t>(width()) * 3;
  for (int y = 0; y < height(); ++y)
    std::memcpy(rgb + row * y, rows_.data() + row * (height() - 1 - y), row);
  return true;
}

bool MujocoRenderer::project(const double world[3], double* x, double* y) const {
  if (!haveFrame_) return false;
  const mjvGLCamera& c = view_;
  double right[3] = {c.forward[1] * c.up[2] - c.forward[2] * c.up[1],
                     c.forward[2] * c.up[0] - c.forward[0] * c.up[2],
                     c.forward[0] * c.up[1] - c.forward[1] * c.up[0]};
  double d[3], along = 0, side = 0, upward = 0;
  for (int i = 0; i < 3; ++i) d[i] = world[i] - c.pos[i];
  for (int i = 0; i < 3; ++i) {
    along += d[i] * c.forward[i];
    side += d[i] * right[i];
    upward += d[i] * c.up[i];
  }
  if (along <= 0) return false;
  // mjr_render's frustum: the camera's vertical extent, its width matched to the frame's aspect.
  const double nearX = side * c.frustum_near / along, nearY = upward * c.frustum_near / along;
  const double halfWidth = 0.5 * width() / height() * (c.frustum_top - c.frustum_bottom);
  *x = (nearX - (c.frustum_center - halfWidth)) / (2 * halfWidth) * width();
  *y = (1 - (nearY - c.frustum_bottom) / (c.frustum_top - c.frustum_bottom)) * height();
  return true;
}

}  // namespace render
}  // namespace e2dc
