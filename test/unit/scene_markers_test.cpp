// The RViz markers of a scene (src/nodes/scene_markers.h), checked against the scene itself:
// every shape has its markers, in its body's frame, at the shape's pose (a capsule's spheres at
// the ends of its axis, in the world where MuJoCo puts them), prisms closed, and the ray list
// the rays.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "e2dc/sim/mujoco_task.h"
#include "e2dc/sim/scene.h"
#include "e2dc/sim/task_registry.h"
#include "scene_markers.h"

namespace e2dc {
namespace nodes {
namespace {

using visualization_msgs::Marker;

sim::Pose poseOf(const geometry_msgs::Pose& p) {
  sim::Pose out;
  out.pos[0] = p.position.x, out.pos[1] = p.position.y, out.pos[2] = p.position.z;
  out.quat[0] = p.orientation.w, out.quat[1] = p.orientation.x;
  out.quat[2] = p.orientation.y, out.quat[3] = p.orientation.z;
  return out;
}

std::unique_ptr<sim::Task> make(const std::string& name) {
  std::string error;
  std::unique_ptr<sim::Task> t = sim::makeTask(name, "", &error);
  EXPECT_TRUE(t) << error;
  return t;
}

int markersFor(const sim::SceneShape& s) {
  return s.kind == sim::ShapeKind::kCapsule ? 3 : 1;
}

TEST(SceneMarkers, EveryShapeInItsBodysFrameAtItsPose) {
  for (const std::string& name : {"hopper", "humanoid", "ant", "bipedal_walker_hardcore"}) {
    SCOPED_TRACE(name);
    std::unique_ptr<sim::Task> task = make(name);
    Rng rng(2);
    std::vector<double> obs(task->spec().obsDim);
    task->reset(rng, obs.data());
    sim::SceneLayout layout;
    task->sceneLayout(&layout);
    const std::vector<std::string> frames = bodyFrames(layout, "actor_3/");
    ASSERT_EQ(frames.size(), layout.bodies.size());
    EXPECT_EQ(frames[0], "actor_3/" + layout.bodies[0]);
    visualization_msgs::MarkerArray arr;
    sceneMarkers(layout, frames, "world", "actor_3/", &arr);
    ASSERT_FALSE(arr.markers.empty());
    EXPECT_EQ(arr.markers[0].action, Marker::DELETEALL);
    size_t next = 1;
    std::map<std::string, std::vector<int>> ids;
    for (const sim::SceneShape& s : layout.shapes) {
      const int n = markersFor(s);
      ASSERT_LE(next + n, arr.markers.size()) << s.name;
      for (int k = 0; k < n; ++k) {
        const Marker& m = arr.markers[next + k];
        EXPECT_EQ(m.header.frame_id, s.body < 0 ? "world" : frames[s.body]) << s.name;
        EXPECT_EQ(m.ns, "actor_3/" + (s.body < 0 ? std::string("world") : layout.bodies[s.body]));
        EXPECT_EQ(m.frame_locked, s.body >= 0);
        EXPECT_FLOAT_EQ(m.color.r, s.rgba[0]);
        EXPECT_FLOAT_EQ(m.color.a, s.rgba[3]);
        ids[m.ns].push_back(m.id);
      }
      const Marker& main = arr.markers[next];
      const sim::Pose at = poseOf(main.pose);
      if (s.kind != sim::ShapeKind::kPlane) {
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(at.pos[i], s.local.pos[i], 1e-12) << s.name;
        for (int i = 0; i < 4; ++i) EXPECT_NEAR(at.quat[i], s.local.quat[i], 1e-12) << s.name;
      }
      if (s.kind == sim::ShapeKind::kCapsule) {
        EXPECT_EQ(main.type, Marker::CYLINDER);
        EXPECT_DOUBLE_EQ(main.scale.z, 2 * s.size[1]);
        for (int end = 0; end < 2; ++end) {
          const Marker& cap = arr.markers[next + 1 + end];
          EXPECT_EQ(cap.type, Marker::SPHERE);
          EXPECT_DOUBLE_EQ(cap.scale.x, 2 * s.size[0]);
          // The sphere's centre is the axis end: local pose * (0, 0, +-half length).
          const double tip[3] = {0, 0, end == 0 ? s.size[1] : -s.size[1]};
          double want[3];
          sim::transformPoint(s.local, tip, want);
          const sim::Pose c = poseOf(cap.pose);
          for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.pos[i], want[i], 1e-12) << s.name;
        }
      }
      if (s.kind == sim::ShapeKind::kPolygon) {
        const size_t corners = s.vertices.size() / 2;
        EXPECT_EQ(main.type, Marker::TRIANGLE_LIST);
        EXPECT_EQ(main.points.size(), 3 * (2 * (corners - 2) + 2 * corners)) << s.name;
        for (const geometry_msgs::Point& p : main.points)
          EXPECT_NEAR(std::fabs(p.z), s.size[0], 1e-12) << "the prism's faces are at +-h";
      }
      next += n;
    }
    EXPECT_EQ(next, arr.markers.size()) << "no marker without a shape";
    for (auto& [ns, list] : ids)
      for (size_t i = 0; i < list.size(); ++i) EXPECT_EQ(list[i], static_cast<int>(i)) << ns;
  }
}

TEST(SceneMarkers, CapsuleEndsAreWhereMujocoPutsTheGeomsAxis) {
  std::unique_ptr<sim::Task> task = make("hopper");
  auto* mj = dynamic_cast<sim::MujocoTask*>(task.get());
  ASSERT_TRUE(mj);
  Rng rng(4);
  std::vector<double> obs(task->spec().obsDim);
  task->reset(rng, obs.data());
  sim::SceneLayout layout;
  std::vector<sim::Pose> poses;
  task->sceneLayout(&layout);
  task->bodyPoses(&poses);
  visualization_msgs::MarkerArray arr;
  sceneMarkers(layout, bodyFrames(layout, ""), "world", "", &arr);
  const mjModel* m = mj->model();
  const mjData* d = mj->data();
  const int foot = mj_name2id(m, mjOBJ_GEOM, "foot_geom");
  ASSERT_GE(foot, 0);
  size_t next = 1;
  for (const sim::SceneShape& s : layout.shapes) {
    if (s.name == "foot_geom") {
      for (int end = 0; end < 2; ++end) {
        const sim::Pose world =
            sim::compose(poses[s.body], poseOf(arr.markers[next + 1 + end].pose));
        const double sign = end == 0 ? 1.0 : -1.0;
        for (int i = 0; i < 3; ++i) {
          const double axis = d->geom_xmat[9 * foot + 3 * i + 2];  // the geom's z in the world
          EXPECT_NEAR(world.pos[i],
                      d->geom_xpos[3 * foot + i] + sign * m->geom_size[3 * foot + 1] * axis, 1e-9);
        }
      }
      return;
    }
    next += markersFor(s);
  }
  FAIL() << "no foot_geom shape";
}

TEST(SceneMarkers, RaysAreOneLineList) {
  std::vector<sim::SceneRay> rays(3);
  for (int i = 0; i < 3; ++i) rays[i].to[0] = i + 1.0, rays[i].from[2] = -i;
  Marker m;
  rayMarker(rays, "world", "walk/", &m);
  EXPECT_EQ(m.type, Marker::LINE_LIST);
  EXPECT_EQ(m.ns, "walk/rays");
  ASSERT_EQ(m.points.size(), 6u);
  EXPECT_DOUBLE_EQ(m.points[5].x, 3.0);
  EXPECT_DOUBLE_EQ(m.points[4].z, -2.0);
}

}  // namespace
}  // namespace nodes
}  // namespace e2dc
