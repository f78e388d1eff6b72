// FrameRenderer on the core tasks, with MuJoCo's real renderer on OSMesa and cairo: the root
// body's first shape shows in its colour where the renderer projects it (and a point beside the
// robot does not), consecutive frames of a moving robot differ, and what cannot be drawn is
// refused with a message.
#include "e2dc/render/frame_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "e2dc/sim/task_registry.h"
#include "e2dc/util/rng.h"

namespace e2dc {
namespace {

constexpr int kW = 480, kH = 480;

struct Frame {
  std::vector<uint8_t> rgb = std::vector<uint8_t>(kW * kH * 3);
  const uint8_t* at(int x, int y) const {
    return rgb.data() + (static_cast<size_t>(y) * kW + x) * 3;
  }
};

// The hue of a colour: its channels less the smallest, as fractions of their sum (shading and
// the white of ambient light change brightness and the smallest channel, not this).
void hue(double r, double g, double b, double out[3]) {
  const double lo = std::min(r, std::min(g, b));
  const double sum = r + g + b - 3 * lo;
  const double c[3] = {r - lo, g - lo, b - lo};
  for (int i = 0; i < 3; ++i) out[i] = sum > 0 ? c[i] / sum : 1.0 / 3;
}

// A lit or shaded pixel of a surface of colour rgba: the same hue, neither black nor white.
bool sameHue(const uint8_t* p, const float* rgba) {
  const int hi = std::max(p[0], std::max(p[1], p[2])), lo = std::min(p[0], std::min(p[1], p[2]));
  if (hi < 30 || hi - lo < 20) return false;
  double a[3], b[3], off = 0;
  hue(p[0], p[1], p[2], a);
  hue(rgba[0], rgba[1], rgba[2], b);
  for (int c = 0; c < 3; ++c) off += std::fabs(a[c] - b[c]);
  return off < 0.15;
}

std::string describe(const uint8_t* p) {
  return "(" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) +
         ")";
}

// How many of the 9 x 9 pixels around (x, y) have the hue of rgba.
int hueCount(const Frame& f, int x, int y, const float* rgba) {
  int n = 0;
  for (int dy = -4; dy <= 4; ++dy)
    for (int dx = -4; dx <= 4; ++dx) n += sameHue(f.at(x + dx, y + dy), rgba);
  return n;
}

// The world position of the layout's first shape of the root body (its frame's origin, which
// lies inside the shape for every core task's root geom), and its colour.
void rootShape(const sim::Task& task, double world[3], const float** rgba,
               sim::SceneLayout* layout) {
  task.sceneLayout(layout);
  std::vector<sim::Pose> poses;
  task.bodyPoses(&poses);
  for (const sim::SceneShape& s : layout->shapes) {
    if (s.body != 0) continue;
    const sim::Pose at = sim::compose(poses[0], s.local);
    for (int i = 0; i < 3; ++i) world[i] = at.pos[i];
    *rgba = s.rgba;
    return;
  }
  FAIL() << task.spec().name << ": no shape on the root body";
}

std::unique_ptr<sim::Task> makeTask(const std::string& name) {
  std::string error;
  auto task = sim::makeTask(name, "", &error);
  EXPECT_TRUE(task) << error;
  return task;
}

// The task after a reset from Rng(seed).
std::unique_ptr<sim::Task> resetTask(const std::string& name, uint64_t seed) {
  auto task = makeTask(name);
  if (!task) return nullptr;
  Rng rng(seed);
  std::vector<double> obs(task->spec().obsDim);
  task->reset(rng, obs.data());
  return task;
}

class RootColour : public ::testing::TestWithParam<const char*> {};

TEST_P(RootColour, RootShapeShowsWhereItProjects) {
  auto task = resetTask(GetParam(), 3);
  ASSERT_TRUE(task);
  std::string error;
  auto renderer = render::FrameRenderer::create(*task, kW, kH, &error);
  ASSERT_TRUE(renderer) << error;
  EXPECT_EQ(renderer->width(), kW);
  EXPECT_EQ(renderer->height(), kH);
  Frame f;
  double px, py;
  double probe[3] = {0, 0, 0};
  EXPECT_FALSE(renderer->project(probe, &px, &py)) << "no frame yet";
  ASSERT_TRUE(renderer->render(*task, f.rgb.data(), &error)) << error;

  double world[3];
  const float* rgba = nullptr;
  sim::SceneLayout layout;
  rootShape(*task, world, &rgba, &layout);
  ASSERT_TRUE(rgba);
  ASSERT_TRUE(renderer->project(world, &px, &py));
  const int x = static_cast<int>(std::lround(px)), y = static_cast<int>(std::lround(py));
  ASSERT_TRUE(x >= 4 && x < kW - 4 && y >= 4 && y < kH - 4) << "at (" << px << ", " << py << ")";
  // Most of the 9 x 9 pixels there (a specular highlight may whiten some).
  EXPECT_GE(hueCount(f, x, y, rgba), 41)
      << GetParam() << ": pixel (" << x << ", " << y << ") is " << describe(f.at(x, y))
      << ", the root's shape has colour (" << rgba[0] << ", " << rgba[1] << ", " << rgba[2] << ")";
  // 60 pixels above it, clear of the robot (or on a part of another colour), it does not.
  ASSERT_GE(y, 64);
  EXPECT_EQ(hueCount(f, x, y - 60, rgba), 0) << GetParam() << ": " << describe(f.at(x, y - 60));
}

INSTANTIATE_TEST_SUITE_P(CoreTasks, RootColour,
                         ::testing::Values("hopper", "walker2d", "halfcheetah", "ant", "humanoid",
                                           "humanoidstandup", "swimmer", "cartpole",
                                           "bipedal_walker", "bipedal_walker_hardcore"));

// While the robot moves, each frame differs from the one before.
class Motion : public ::testing::TestWithParam<const char*> {};

TEST_P(Motion, ConsecutiveFramesDiffer) {
  auto task = makeTask(GetParam());
  ASSERT_TRUE(task);
  Rng rng(5);
  const sim::TaskSpec& spec = task->spec();
  std::vector<double> obs(spec.obsDim), action(spec.actDim, 0.8);
  task->reset(rng, obs.data());
  std::string error;
  auto renderer = render::FrameRenderer::create(*task, kW, kH, &error);
  ASSERT_TRUE(renderer) << error;
  Frame last, now;
  ASSERT_TRUE(renderer->render(*task, last.rgb.data(), &error)) << error;
  for (int step = 0; step < 5; ++step) {
    sim::StepResult r;
    ASSERT_TRUE(task->step(action.data(), spec.actDim, obs.data(), &r, &error)) << error;
    ASSERT_TRUE(renderer->render(*task, now.rgb.data(), &error)) << error;
    int changed = 0;
    for (size_t i = 0; i < now.rgb.size(); i += 3)
      changed += now.rgb[i] != last.rgb[i] || now.rgb[i + 1] != last.rgb[i + 1] ||
                 now.rgb[i + 2] != last.rgb[i + 2];
    EXPECT_GT(changed, 20) << GetParam() << ": step " << step << " changed " << changed
                           << " pixels";
    std::swap(last, now);
  }
}

INSTANTIATE_TEST_SUITE_P(CoreTasks, Motion,
                         ::testing::Values("hopper", "halfcheetah", "bipedal_walker"));

// The walker in Gymnasium's look: the sky's colour at the top left, the hull's exact fill at its
// origin, and the view scrolls with the hull (its x stays at a fifth of the viewport).
TEST(PlanarRenderer, GymnasiumViewport) {
  auto task = makeTask("bipedal_walker");
  ASSERT_TRUE(task);
  Rng rng(1);
  std::vector<double> obs(24), action = {1, -1, -1, 1};
  task->reset(rng, obs.data());
  std::string error;
  auto renderer = render::FrameRenderer::create(*task, 600, 400, &error);
  ASSERT_TRUE(renderer) << error;
  std::vector<uint8_t> rgb(600 * 400 * 3);
  for (int step = 0; step < 40; ++step) {
    sim::StepResult r;
    ASSERT_TRUE(task->step(action.data(), 4, obs.data(), &r, &error)) << error;
    ASSERT_TRUE(renderer->render(*task, rgb.data(), &error)) << error;
    std::vector<sim::Pose> poses;
    task->bodyPoses(&poses);
    double x, y;
    ASSERT_TRUE(renderer->project(poses[0].pos, &x, &y));
    EXPECT_NEAR(x, 4 * 30, 1e-9);  // Gymnasium's scroll: hull x - VIEWPORT_W / SCALE / 5
    EXPECT_NEAR(y, 400 - poses[0].pos[2] * 30, 1e-9);
    const uint8_t* hull = rgb.data() + (std::lround(y) * 600 + std::lround(x)) * 3;
    EXPECT_EQ(describe(hull), "(127, 51, 229)") << "step " << step;
  }
  EXPECT_EQ(describe(rgb.data()), "(215, 215, 255)");
}

// A task with nothing to draw (neither MuJoCo nor a scene) and a bad size are refused.
class Blank : public sim::Task {
 public:
  Blank() { spec_.name = "blank", spec_.obsDim = 1, spec_.actDim = 1, spec_.dt = 0.1; }
  const sim::TaskSpec& spec() const override { return spec_; }
  void reset(Rng&, double* obs) override { obs[0] = 0; }
  bool step(const double*, int, double* obs, sim::StepResult*, std::string*) override {
    obs[0] = 0;
    return true;
  }
  void observe(double* obs) const override { obs[0] = 0; }
  int episodeStep() const override { return 0; }
  std::vector<double> getState() const override { return {}; }
  bool setState(const std::vector<double>&, std::string*) override { return true; }

 private:
  sim::TaskSpec spec_;
};

TEST(FrameRenderer, RefusesWhatItCannotDraw) {
  Blank blank;
  std::string error;
  EXPECT_FALSE(render::FrameRenderer::create(blank, kW, kH, &error));
  EXPECT_NE(error.find("cannot render task 'blank': it is not a MuJoCo task"), std::string::npos)
      << error;
  auto hopper = makeTask("hopper");
  ASSERT_TRUE(hopper);
  EXPECT_FALSE(render::FrameRenderer::create(*hopper, 0, kH, &error));
  EXPECT_NE(error.find("width and height must be 1 .. 8192"), std::string::npos) << error;
  // A renderer made for one task refuses to draw another.
  auto renderer = render::FrameRenderer::create(*hopper, 64, 64, &error);
  ASSERT_TRUE(renderer) << error;
  auto cheetah = makeTask("halfcheetah");
  ASSERT_TRUE(cheetah);
  std::vector<uint8_t> rgb(64 * 64 * 3);
  EXPECT_FALSE(renderer->render(*cheetah, rgb.data(), &error));
  EXPECT_NE(error.find("given task 'halfcheetah', which has another model"), std::string::npos)
      << error;
}

// Shadows off: another frame of the same state (MuJoCo's lighting differs beyond the shadow on
// the floor), still with the root's colour at the root.
TEST(MujocoRenderer, ShadowsOff) {
  auto task = resetTask("hopper", 0);
  ASSERT_TRUE(task);
  std::string error;
  render::RenderOptions plain;
  plain.shadows = false;
  auto lit = render::FrameRenderer::create(*task, kW, kH, &error);
  auto flat = render::FrameRenderer::create(*task, kW, kH, &error, plain);
  ASSERT_TRUE(lit && flat) << error;
  Frame a, b;
  ASSERT_TRUE(lit->render(*task, a.rgb.data(), &error)) << error;
  ASSERT_TRUE(flat->render(*task, b.rgb.data(), &error)) << error;
  long differ = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) differ += a.rgb[i] != b.rgb[i];
  EXPECT_GT(differ, 1000);
  double world[3], x, y;
  const float* rgba = nullptr;
  sim::SceneLayout layout;
  rootShape(*task, world, &rgba, &layout);
  ASSERT_TRUE(rgba && flat->project(world, &x, &y));
  EXPECT_GE(hueCount(b, static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)), rgba),
            41);
}

// Frames larger than the model's offscreen buffer (640 x 480 unless the model says) and of any
// shape: the offscreen buffer grows.
TEST(MujocoRenderer, AnySize) {
  auto task = resetTask("hopper", 0);
  ASSERT_TRUE(task);
  for (const auto& size : std::vector<std::pair<int, int>>{{1280, 720}, {33, 17}}) {
    std::string error;
    auto r = render::FrameRenderer::create(*task, size.first, size.second, &error);
    ASSERT_TRUE(r) << error;
    std::vector<uint8_t> rgb(size.first * size.second * 3, 7);
    ASSERT_TRUE(r->render(*task, rgb.data(), &error)) << error;
    double x, y;
    std::vector<sim::Pose> poses;
    task->bodyPoses(&poses);
    ASSERT_TRUE(r->project(poses[0].pos, &x, &y));
    EXPECT_TRUE(x > 0 && x < size.first && y > 0 && y < size.second) << x << ", " << y;
  }
}

}  // namespace
}  // namespace e2dc
