// The scene description (sim/scene.h) against the engines' own answers: for every MuJoCo task,
// each shape placed in its body's pose is where MuJoCo's visualiser puts that geom, in its colour,
// and the shapes are exactly the geoms the visualiser draws; for the Box2D walkers, the bodies'
// poses agree with the observation's joint angles and ground contacts, the terrain is the task's,
// and the rays end where the lidar reads.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/bipedal_walker_task.h"
#include "e2dc/sim/mujoco_task.h"
#include "e2dc/sim/scene.h"
#include "e2dc/sim/task_registry.h"

namespace e2dc {
namespace sim {
namespace {

std::unique_ptr<Task> make(const std::string& name) {
  std::string error;
  std::unique_ptr<Task> task = makeTask(name, "", &error);
  EXPECT_TRUE(task) << name << ": " << error;
  return task;
}

// Runs an episode start and `steps` steps of a random action sequence (restarting episodes).
void drive(Task* task, int steps, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> obs(task->spec().obsDim), action(task->spec().actDim);
  task->reset(rng, obs.data());
  for (int s = 0; s < steps; ++s) {
    for (double& a : action) a = rng.uniform(-1.0, 1.0);
    StepResult r;
    std::string error;
    ASSERT_TRUE(task->step(action.data(), task->spec().actDim, obs.data(), &r, &error)) << error;
    if (r.terminated || r.truncated) task->reset(rng, obs.data());
  }
}

void quatToMat(const double q[4], double m[9]) {
  mju_quat2Mat(m, q);
}

// The visualiser's size of a shape: spheres (r, r, r), capsules and cylinders (r, r, half
// length); boxes and ellipsoids as the model gives them.
void visualiserSize(const SceneShape& s, double out[3]) {
  const bool round = s.kind == ShapeKind::kSphere;
  const bool axial = s.kind == ShapeKind::kCapsule || s.kind == ShapeKind::kCylinder;
  out[0] = s.size[0];
  out[1] = round || axial ? s.size[0] : s.size[1];
  out[2] = round ? s.size[0] : (axial ? s.size[1] : s.size[2]);
}

TEST(Scene, ComposeAgreesWithMujocosQuaternionAlgebra) {
  Rng rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    Pose a, b;
    for (Pose* p : {&a, &b}) {
      for (double& v : p->pos) v = rng.uniform(-2, 2);
      for (double& v : p->quat) v = rng.normal();
      mju_normalize4(p->quat);
    }
    const Pose c = compose(a, b);
    double q[4], v[3];
    mju_mulQuat(q, a.quat, b.quat);
    mju_rotVecQuat(v, b.pos, a.quat);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(c.quat[i], q[i], 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.pos[i], a.pos[i] + v[i], 1e-12);
    double p[3];
    transformPoint(a, b.pos, p);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], c.pos[i], 1e-12);
  }
}

TEST(Scene, EveryMujocoShapeIsWhereMujocosVisualiserDrawsIt) {
  int tasksChecked = 0;
  for (const std::string& name : taskNames()) {
    std::unique_ptr<Task> task = make(name);
    auto* mj = dynamic_cast<MujocoTask*>(task.get());
    if (!mj) continue;
    ++tasksChecked;
    SCOPED_TRACE(name);
    drive(task.get(), 60, 11);
    SceneLayout layout;
    std::vector<Pose> poses;
    task->sceneLayout(&layout);
    task->bodyPoses(&poses);
    const mjModel* m = mj->model();
    ASSERT_EQ(static_cast<int>(layout.bodies.size()), m->nbody - 1);
    ASSERT_EQ(poses.size(), layout.bodies.size());
    for (size_t b = 0; b < layout.bodies.size(); ++b) {
      EXPECT_FALSE(layout.bodies[b].empty());
      for (size_t c = 0; c < b; ++c) EXPECT_NE(layout.bodies[b], layout.bodies[c]);
    }

    // What MuJoCo's own visualiser would draw with its default options (geom groups 0-2).
    mjvOption opt;
    mjv_defaultOption(&opt);
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    mjvScene scn;
    mjv_defaultScene(&scn);
    mjv_makeScene(m, &scn, 2000);
    mjv_updateScene(m, mj->data(), &opt, nullptr, &cam, mjCAT_ALL, &scn);
    std::vector<const mjvGeom*> drawn;
    for (int i = 0; i < scn.ngeom; ++i)
      if (scn.geoms[i].objtype == mjOBJ_GEOM) drawn.push_back(&scn.geoms[i]);
    std::sort(drawn.begin(), drawn.end(),
              [](const mjvGeom* x, const mjvGeom* y) { return x->objid < y->objid; });
    ASSERT_EQ(layout.shapes.size(), drawn.size()) << "one shape per geom the visualiser draws";
    for (size_t s = 0; s < drawn.size(); ++s) {
      const SceneShape& shape = layout.shapes[s];
      const mjvGeom& g = *drawn[s];
      SCOPED_TRACE(shape.name);
      EXPECT_EQ(shape.body, m->geom_bodyid[g.objid] - 1);
      const Pose world = shape.body < 0 ? shape.local : compose(poses[shape.body], shape.local);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(world.pos[i], g.pos[i], 1e-5);
      double mat[9];
      quatToMat(world.quat, mat);
      for (int i = 0; i < 9; ++i) EXPECT_NEAR(mat[i], g.mat[i], 1e-5);
      for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(shape.rgba[i], g.rgba[i]);
      double size[3];
      visualiserSize(shape, size);
      if (shape.kind != ShapeKind::kPlane)
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(size[i], g.size[i], 1e-6);
    }
    mjv_freeScene(&scn);
  }
  EXPECT_GE(tasksChecked, 8) << "the core MuJoCo tasks";
}

TEST(Scene, MujocoLayoutNamesEveryShapeOnce) {
  for (const std::string& name : {"hopper", "humanoid", "ant", "cartpole"}) {
    std::unique_ptr<Task> task = make(name);
    SceneLayout layout;
    task->sceneLayout(&layout);
    ASSERT_FALSE(layout.shapes.empty()) << name;
    for (size_t i = 0; i < layout.shapes.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        EXPECT_NE(layout.shapes[i].name, layout.shapes[j].name) << name;
    EXPECT_EQ(task->sceneVersion(), 0u) << name << ": a MuJoCo layout never changes";
  }
}

class WalkerScene : public ::testing::TestWithParam<bool> {};

TEST_P(WalkerScene, BodiesAgreeWithTheObservation) {
  const bool hardcore = GetParam();
  std::unique_ptr<Task> task = make(hardcore ? "bipedal_walker_hardcore" : "bipedal_walker");
  auto* walker = dynamic_cast<BipedalWalkerTask*>(task.get());
  ASSERT_TRUE(walker);
  Rng rng(5);
  std::vector<double> obs(24);
  // Standing still, then walking on random actions: check both.
  task->reset(rng, obs.data());
  for (int phase = 0; phase < 2; ++phase) {
    for (int s = 0; s < 40; ++s) {
      double a[4] = {0, 0, 0, 0};
      if (phase == 1)
        for (double& v : a) v = rng.uniform(-1, 1);
      StepResult r;
      std::string error;
      ASSERT_TRUE(task->step(a, 4, obs.data(), &r, &error)) << error;
      ASSERT_FALSE(r.terminated) << "phase " << phase << " step " << s;
    }
    SceneLayout layout;
    std::vector<Pose> poses;
    task->sceneLayout(&layout);
    task->bodyPoses(&poses);
    ASSERT_EQ(layout.bodies.size(), 5u);
    ASSERT_EQ(poses.size(), 5u);
    double root[3], rootQ[4];
    task->rootPose(root, rootQ);
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(poses[0].pos[i], root[i]);
    for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(poses[0].quat[i], rootQ[i]);
    // A planar body's angle from its quaternion (a rotation by -angle about y).
    auto angle = [&](int b) { return -2.0 * std::atan2(poses[b].quat[2], poses[b].quat[0]); };
    for (int leg = 0; leg < 2; ++leg) {
      const double* o = obs.data() + 4 + 5 * leg;
      EXPECT_NEAR(angle(1 + 2 * leg) - angle(0), o[0], 1e-5) << "hip " << leg;
      EXPECT_NEAR(angle(2 + 2 * leg) - angle(1 + 2 * leg), o[2] - 1.0, 1e-5) << "knee " << leg;
    }
    // Each body's polygon in the world; a lower leg touching the ground reaches the terrain.
    const BipedalTerrain& terrain = walker->terrain();
    for (int b = 0; b < 5; ++b) {
      const SceneShape& shape = layout.shapes[b];
      ASSERT_EQ(shape.body, b);
      ASSERT_EQ(shape.kind, ShapeKind::kPolygon);
      const Pose at = compose(poses[b], shape.local);
      double lowest = 1e9, lowestX = 0;
      for (size_t k = 0; k + 1 < shape.vertices.size(); k += 2) {
        const double local[3] = {shape.vertices[k], shape.vertices[k + 1], 0.0};
        double w[3];
        transformPoint(at, local, w);
        if (w[2] < lowest) lowest = w[2], lowestX = w[0];
      }
      if (b == 2 || b == 4) {
        const double contact = obs[4 + 5 * ((b - 2) / 2) + 4];
        const int i = static_cast<int>(lowestX / bipedal::kTerrainStep);
        const double ground = terrain.y[std::min(std::max(i, 0), bipedal::kTerrainLength - 1)];
        if (contact > 0.5 && terrain.polygons.empty())
          EXPECT_NEAR(lowest, ground, 0.05) << "lower leg " << b << " touches the ground";
        EXPECT_GT(lowest, ground - 0.05) << "lower leg " << b << " is not below the ground";
      }
    }
    // The terrain is the task's; the rays end where the lidar reads.
    size_t ground = 0, obstacles = 0;
    for (const SceneShape& s : layout.shapes) {
      if (s.body >= 0) continue;
      (s.name.rfind("ground_", 0) == 0 ? ground : obstacles) += 1;
    }
    EXPECT_EQ(ground, static_cast<size_t>(bipedal::kTerrainLength - 1));
    EXPECT_EQ(obstacles, terrain.polygons.size());
    const SceneShape& g7 = layout.shapes[5 + 7];
    EXPECT_DOUBLE_EQ(g7.vertices[6], terrain.x[7]);  // counter-clockwise: the top left is last
    EXPECT_DOUBLE_EQ(g7.vertices[7], terrain.y[7]);
    std::vector<SceneRay> rays;
    task->sceneRays(&rays);
    ASSERT_EQ(rays.size(), 10u);
    for (int i = 0; i < 10; ++i) {
      const double dx = rays[i].to[0] - rays[i].from[0], dz = rays[i].to[2] - rays[i].from[2];
      EXPECT_NEAR(std::hypot(dx, dz) / BipedalWalkerTask::kLidarRange, obs[14 + i], 1e-9);
      EXPECT_DOUBLE_EQ(rays[i].from[0], root[0]);
    }
  }
}

TEST_P(WalkerScene, NewTerrainIsANewLayoutVersion) {
  std::unique_ptr<Task> task = make(GetParam() ? "bipedal_walker_hardcore" : "bipedal_walker");
  auto* walker = dynamic_cast<BipedalWalkerTask*>(task.get());
  Rng rng(8);
  std::vector<double> obs(24);
  task->reset(rng, obs.data());
  const uint64_t first = task->sceneVersion();
  SceneLayout a, b;
  task->sceneLayout(&a);
  task->reset(rng, obs.data());
  EXPECT_NE(task->sceneVersion(), first);
  task->sceneLayout(&b);
  const size_t far = 5 + 100;  // ground_100, beyond the flat start pad
  ASSERT_GT(a.shapes.size(), far);
  ASSERT_GT(b.shapes.size(), far);
  EXPECT_NE(a.shapes[far].vertices, b.shapes[far].vertices) << "the new episode's terrain";
  EXPECT_DOUBLE_EQ(b.shapes[far].vertices[7], walker->terrain().y[100]);
}

INSTANTIATE_TEST_SUITE_P(Terrains, WalkerScene, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? "Hardcore" : "Normal";
                         });

}  // namespace
}  // namespace sim
}  // namespace e2dc
