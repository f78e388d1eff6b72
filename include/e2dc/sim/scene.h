// What a task looks like, engine-neutral, for tf frames, RViz markers and pictures: the bodies
// (frames that move) and the visual shapes fixed to them or to the world. A layout changes only
// when the task's sceneVersion() changes (a Box2D episode builds new terrain); body poses change
// every step. Lengths in metres (Box2D units for the walkers), quaternions w, x, y, z.
#pragma once

#include <string>
#include <vector>

namespace e2dc {
namespace sim {

struct Pose {
  double pos[3] = {0, 0, 0};
  double quat[4] = {1, 0, 0, 0};
};

enum class ShapeKind {
  kBox,        // size: half extents x, y, z
  kSphere,     // size[0]: radius
  kCapsule,    // size[0]: radius, size[1]: half length of the cylinder part, along z
  kCylinder,   // size[0]: radius, size[1]: half length, along z
  kEllipsoid,  // size: semi-axes x, y, z
  kPlane,      // size[0], size[1]: half extents in x, y (0: unbounded); the normal is +z
  kMesh,       // vertices: triangles, 9 values each (three corners x, y, z in the shape's frame)
  kPolygon,    // vertices: a convex outline, (x, y) pairs in the shape's x-y plane, counter-
               // clockwise; size[0]: half thickness along z (the prism that stands for it in 3-D)
};

const char* shapeKindName(ShapeKind kind);

struct SceneShape {
  std::string name;  // unique in the layout: the geom's name, or "<body>_<index>"
  int body = -1;     // index into SceneLayout::bodies; -1: fixed in the world frame
  ShapeKind kind = ShapeKind::kBox;
  double size[3] = {0, 0, 0};
  Pose local;                    // the shape's frame in its body's frame (or the world's)
  float rgba[4] = {1, 1, 1, 1};  // in [0, 1]
  std::vector<double> vertices;  // kMesh and kPolygon only (see ShapeKind)
};

struct SceneLayout {
  std::vector<std::string> bodies;  // unique names of the moving frames
  std::vector<SceneShape> shapes;
};

// A straight segment in the world frame, e.g. a lidar ray from its origin to what it hit.
struct SceneRay {
  double from[3] = {0, 0, 0};
  double to[3] = {0, 0, 0};
};

// The world pose of a frame placed at `local` in a frame at `parent`: parent * local.
Pose compose(const Pose& parent, const Pose& local);

// A point given in a frame at `pose`, in the frame the pose is given in.
void transformPoint(const Pose& pose, const double in[3], double out[3]);

}  // namespace sim
}  // namespace e2dc
