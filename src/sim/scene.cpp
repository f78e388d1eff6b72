#include "e2dc/sim/scene.h"

namespace e2dc {
namespace sim {

const char* shapeKindName(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kCapsule:
      return "capsule";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kEllipsoid:
      return "ellipsoid";
    case ShapeKind::kPlane:
      return "plane";
    case ShapeKind::kMesh:
      return "mesh";
    case ShapeKind::kPolygon:
      return "polygon";
  }
  return "unknown";
}

namespace {

// q * v * conj(q) for a unit quaternion q (w, x, y, z).
void rotate(const double q[4], const double v[3], double out[3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  // t = 2 * cross(q.xyz, v); out = v + w * t + cross(q.xyz, t)
  const double tx = 2 * (y * v[2] - z * v[1]);
  const double ty = 2 * (z * v[0] - x * v[2]);
  const double tz = 2 * (x * v[1] - y * v[0]);
  out[0] = v[0] + w * tx + (y * tz - z * ty);
  out[1] = v[1] + w * ty + (z * tx - x * tz);
  out[2] = v[2] + w * tz + (x * ty - y * tx);
}

}  // namespace

void transformPoint(const Pose& pose, const double in[3], double out[3]) {
  double r[3];
  rotate(pose.quat, in, r);
  for (int i = 0; i < 3; ++i) out[i] = pose.pos[i] + r[i];
}

Pose compose(const Pose& parent, const Pose& local) {
  Pose out;
  transformPoint(parent, local.pos, out.pos);
  const double* a = parent.quat;
  const double* b = local.quat;
  out.quat[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out.quat[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out.quat[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out.quat[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  return out;
}

}  // namespace sim
}  // namespace e2dc
