#include "scene_markers.h"

namespace e2dc {
namespace nodes {

namespace {

using sim::ShapeKind;
using visualization_msgs::Marker;

constexpr double kUnboundedPlane = 100.0;  // m: the side drawn for a plane of size 0
constexpr double kPlaneThickness = 0.002;  // m

void setPose(const sim::Pose& p, geometry_msgs::Pose* out) {
  out->position.x = p.pos[0];
  out->position.y = p.pos[1];
  out->position.z = p.pos[2];
  out->orientation.w = p.quat[0];
  out->orientation.x = p.quat[1];
  out->orientation.y = p.quat[2];
  out->orientation.z = p.quat[3];
}

// The pose `offset` along the shape's own z.
sim::Pose alongZ(const sim::Pose& at, double offset) {
  sim::Pose shift;
  shift.pos[2] = offset;
  return sim::compose(at, shift);
}

geometry_msgs::Point point(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

// A convex outline extruded to +-h along z: both caps as fans and the sides as two triangles
// per edge.
void prism(const std::vector<double>& xy, double h, std::vector<geometry_msgs::Point>* out) {
  const size_t n = xy.size() / 2;
  auto at = [&](size_t i, double z) { return point(xy[2 * (i % n)], xy[2 * (i % n) + 1], z); };
  for (size_t i = 1; i + 1 < n; ++i) {
    for (const double z : {h, -h}) {
      out->push_back(at(0, z));
      out->push_back(at(z > 0 ? i : i + 1, z));
      out->push_back(at(z > 0 ? i + 1 : i, z));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    out->push_back(at(i, -h));
    out->push_back(at(i + 1, -h));
    out->push_back(at(i + 1, h));
    out->push_back(at(i, -h));
    out->push_back(at(i + 1, h));
    out->push_back(at(i, h));
  }
}

}  // namespace

void setTransform(const sim::Pose& p, const ros::Time& stamp, geometry_msgs::TransformStamped* t) {
  t->header.stamp = stamp;
  t->transform.translation.x = p.pos[0];
  t->transform.translation.y = p.pos[1];
  t->transform.translation.z = p.pos[2];
  t->transform.rotation.w = p.quat[0];
  t->transform.rotation.x = p.quat[1];
  t->transform.rotation.y = p.quat[2];
  t->transform.rotation.z = p.quat[3];
}

std::vector<std::string> bodyFrames(const sim::SceneLayout& layout, const std::string& prefix) {
  std::vector<std::string> frames;
  frames.reserve(layout.bodies.size());
  for (const std::string& b : layout.bodies) frames.push_back(prefix + b);
  return frames;
}

void sceneMarkers(const sim::SceneLayout& layout, const std::vector<std::string>& frames,
                  const std::string& worldFrame, const std::string& prefix,
                  visualization_msgs::MarkerArray* out) {
  out->markers.clear();
  Marker clear;
  clear.header.frame_id = worldFrame;
  clear.action = Marker::DELETEALL;
  out->markers.push_back(clear);
  std::vector<int> nextId(layout.bodies.size() + 1, 0);  // per namespace; the last is the world's
  for (const sim::SceneShape& s : layout.shapes) {
    const bool world = s.body < 0;
    Marker m;
    m.header.frame_id = world ? worldFrame : frames[s.body];
    m.ns = prefix + (world ? std::string("world") : layout.bodies[s.body]);
    m.action = Marker::ADD;
    m.frame_locked = !world;
    m.color.r = s.rgba[0];
    m.color.g = s.rgba[1];
    m.color.b = s.rgba[2];
    m.color.a = s.rgba[3];
    m.scale.x = m.scale.y = m.scale.z = 1.0;
    setPose(s.local, &m.pose);
    int& id = nextId[world ? layout.bodies.size() : s.body];
    auto add = [&](Marker marker) {
      marker.id = id++;
      out->markers.push_back(std::move(marker));
    };
    const double* z = s.size;
    switch (s.kind) {
      case ShapeKind::kSphere:
        m.type = Marker::SPHERE;
        m.scale.x = m.scale.y = m.scale.z = 2 * z[0];
        add(m);
        break;
      case ShapeKind::kBox:
      case ShapeKind::kEllipsoid:  // RViz's sphere takes three diameters
        m.type = s.kind == ShapeKind::kBox ? Marker::CUBE : Marker::SPHERE;
        m.scale.x = 2 * z[0], m.scale.y = 2 * z[1], m.scale.z = 2 * z[2];
        add(m);
        break;
      case ShapeKind::kCylinder:
      case ShapeKind::kCapsule: {
        m.type = Marker::CYLINDER;
        m.scale.x = m.scale.y = 2 * z[0];
        m.scale.z = 2 * z[1];
        add(m);
        if (s.kind == ShapeKind::kCapsule) {
          Marker cap = m;
          cap.type = Marker::SPHERE;
          cap.scale.z = 2 * z[0];
          for (const double end : {z[1], -z[1]}) {
            setPose(alongZ(s.local, end), &cap.pose);
            add(cap);
          }
        }
        break;
      }
      case ShapeKind::kPlane:
        m.type = Marker::CUBE;
        m.scale.x = z[0] > 0 ? 2 * z[0] : kUnboundedPlane;
        m.scale.y = z[1] > 0 ? 2 * z[1] : kUnboundedPlane;
        m.scale.z = kPlaneThickness;
        setPose(alongZ(s.local, -kPlaneThickness / 2), &m.pose);  // its top face is the plane
        add(m);
        break;
      case ShapeKind::kMesh:
        m.type = Marker::TRIANGLE_LIST;
        for (size_t i = 0; i + 2 < s.vertices.size(); i += 3)
          m.points.push_back(point(s.vertices[i], s.vertices[i + 1], s.vertices[i + 2]));
        add(m);
        break;
      case ShapeKind::kPolygon:
        m.type = Marker::TRIANGLE_LIST;
        prism(s.vertices, z[0], &m.points);
        add(m);
        break;
    }
  }
}

void rayMarker(const std::vector<sim::SceneRay>& rays, const std::string& worldFrame,
               const std::string& prefix, visualization_msgs::Marker* out) {
  out->header.frame_id = worldFrame;
  out->ns = prefix + "rays";
  out->id = 0;
  out->type = Marker::LINE_LIST;
  out->action = Marker::ADD;
  out->pose.orientation.w = 1.0;
  out->scale.x = 0.02;  // line width, m
  out->color.r = 1.0f;
  out->color.g = 0.2f;
  out->color.b = 0.2f;
  out->color.a = 1.0f;
  out->points.resize(2 * rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    out->points[2 * i] = point(rays[i].from[0], rays[i].from[1], rays[i].from[2]);
    out->points[2 * i + 1] = point(rays[i].to[0], rays[i].to[1], rays[i].to[2]);
  }
}

}  // namespace nodes
}  // namespace e2dc
