// A task's scene (sim/scene.h) as RViz messages: one marker per shape (a capsule as a cylinder
// and two spheres, a plane as a thin box, a polygon as a prism of triangles, a mesh as its
// triangles), each in its body's tf frame with frame_locked set, so the markers are published
// once per layout and follow the tf transforms; and the task's rays as one line list.
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "e2dc/sim/scene.h"

namespace e2dc {
namespace nodes {

// A pose as a tf transform's translation and rotation, with its stamp (frames untouched).
void setTransform(const sim::Pose& pose, const ros::Time& stamp,
                  geometry_msgs::TransformStamped* out);

// The tf frame names of a layout's bodies: <prefix><body name>.
std::vector<std::string> bodyFrames(const sim::SceneLayout& layout, const std::string& prefix);

// The markers of a layout: a DELETEALL first (clearing a previous layout's), then each shape's.
// Shapes of body b are in frames[b], world-fixed ones in worldFrame; marker namespaces are
// <prefix><body name> (or <prefix>world), so RViz can show or hide each body.
void sceneMarkers(const sim::SceneLayout& layout, const std::vector<std::string>& frames,
                  const std::string& worldFrame, const std::string& prefix,
                  visualization_msgs::MarkerArray* out);

// The rays as a LINE_LIST marker in worldFrame (namespace <prefix>rays).
void rayMarker(const std::vector<sim::SceneRay>& rays, const std::string& worldFrame,
               const std::string& prefix, visualization_msgs::Marker* out);

}  // namespace nodes
}  // namespace e2dc
