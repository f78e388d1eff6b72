#include "planar_renderer.h"

#include <algorithm>

namespace e2dc {
namespace render {

constexpr double PlanarRenderer::kSky[3];

bool PlanarRenderer::canDraw(const sim::SceneLayout& layout, std::string* why) {
  if (layout.bodies.empty() || layout.shapes.empty()) {
    *why = "it describes no scene (no bodies or shapes)";
    return false;
  }
  for (const sim::SceneShape& s : layout.shapes) {
    if (s.kind != sim::ShapeKind::kPolygon) {
      *why = std::string("its shape '") + s.name + "' is a " + sim::shapeKindName(s.kind) +
             ", and only polygon scenes are drawn in 2-D";
      return false;
    }
  }
  return true;
}

PlanarRenderer::PlanarRenderer(int width, int height)
    : FrameRenderer(width, height),
      frame_(width, height),
      pixelsPerUnit_(kScale * std::min(width / kViewportWidth, height / kViewportHeight)) {}

std::unique_ptr<FrameRenderer> PlanarRenderer::create(const sim::Task& task, int width, int height,
                                                      std::string* error) {
  std::unique_ptr<PlanarRenderer> r(new PlanarRenderer(width, height));
  r->taskName_ = task.spec().name;
  if (!r->frame_.ok()) {
    if (error) *error = "cannot render task '" + r->taskName_ + "': cairo cannot make a surface";
    return nullptr;
  }
  if (!r->refreshLayout(task, error)) return nullptr;
  return r;
}

bool PlanarRenderer::refreshLayout(const sim::Task& task, std::string* error) {
  task.sceneLayout(&layout_);
  version_ = task.sceneVersion();
  std::string why;
  if (!canDraw(layout_, &why)) {
    if (error) *error = "cannot render task '" + task.spec().name + "': " + why;
    return false;
  }
  order_.clear();
  for (size_t i = 0; i < layout_.shapes.size(); ++i)
    if (layout_.shapes[i].body >= 0) order_.push_back(static_cast<int>(i));
  return true;
}

void PlanarRenderer::drawShape(const sim::SceneShape& shape, const sim::Pose& pose,
                               double outline) {
  cairo_t* cr = frame_.cr();
  const sim::Pose at = sim::compose(pose, shape.local);
  const size_t n = shape.vertices.size() / 2;
  for (size_t k = 0; k < n; ++k) {
    const double local[3] = {shape.vertices[2 * k], shape.vertices[2 * k + 1], 0.0};
    double world[3], x, y;
    sim::transformPoint(at, local, world);
    project(world, &x, &y);
    if (k == 0)
      cairo_move_to(cr, x, y);
    else
      cairo_line_to(cr, x, y);
  }
  cairo_close_path(cr);
  const float* c = shape.rgba;
  cairo_set_source_rgb(cr, c[0], c[1], c[2]);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, outline * c[0], outline * c[1], outline * c[2]);
  cairo_stroke(cr);
}

bool PlanarRenderer::render(sim::Task& task, uint8_t* rgb, std::string* error) {
  if (task.spec().name != taskName_) {
    if (error)
      *error = "renderer for task '" + taskName_ + "' given task '" + task.spec().name + "'";
    return false;
  }
  if (task.sceneVersion() != version_ && !refreshLayout(task, error)) return false;
  task.bodyPoses(&poses_);
  if (poses_.size() != layout_.bodies.size()) {
    if (error)
      *error = "task '" + taskName_ + "' gave " + std::to_string(poses_.size()) +
               " body poses for " + std::to_string(layout_.bodies.size()) + " bodies";
    return false;
  }
  scroll_ = poses_[0].pos[0] - kViewportWidth / kScale / 5;
  haveFrame_ = true;

  cairo_t* cr = frame_.cr();
  cairo_set_source_rgb(cr, kSky[0] / 255, kSky[1] / 255, kSky[2] / 255);
  cairo_paint(cr);
  cairo_set_line_width(cr, std::max(1.0, pixelsPerUnit_ / kScale));
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  const double viewWidth = width() / pixelsPerUnit_;
  const sim::Pose world;
  for (const sim::SceneShape& s : layout_.shapes) {
    if (s.body >= 0) continue;
    // Skip what lies wholly outside the view (the terrain is long).
    const sim::Pose at = sim::compose(world, s.local);
    double lo = 1e300, hi = -1e300;
    for (size_t k = 0; k < s.vertices.size(); k += 2) {
      const double local[3] = {s.vertices[k], s.vertices[k + 1], 0.0};
      double p[3];
      sim::transformPoint(at, local, p);
      lo = std::min(lo, p[0]);
      hi = std::max(hi, p[0]);
    }
    if (hi < scroll_ || lo > scroll_ + viewWidth) continue;
    drawShape(s, world, 1.0);
  }
  // Farthest first: the depth is the shape's world y.
  auto depth = [&](int i) {
    const sim::SceneShape& s = layout_.shapes[i];
    return sim::compose(poses_[s.body], s.local).pos[1];
  };
  // An insertion sort: stable, in place, and the bodies are few.
  for (size_t i = 1; i < order_.size(); ++i)
    for (size_t j = i; j > 0 && depth(order_[j]) > depth(order_[j - 1]); --j)
      std::swap(order_[j], order_[j - 1]);
  for (int i : order_) drawShape(layout_.shapes[i], poses_[layout_.shapes[i].body], 0.6);
  frame_.toRgb(rgb);
  return true;
}

bool PlanarRenderer::project(const double world[3], double* x, double* y) const {
  if (!haveFrame_) return false;
  *x = (world[0] - scroll_) * pixelsPerUnit_;
  *y = height() - world[2] * pixelsPerUnit_;
  return true;
}

}  // namespace render
}  // namespace e2dc
