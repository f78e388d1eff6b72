// sim_node: a core task stepped on e2dc/Action, publishing e2dc/Observation
// (docs/ros_interface.md).
#include <ros/ros.h>

#include <stdexcept>

#include "sim_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim");
  ros::NodeHandle nh, pnh("~");
  try {
    e2dc::nodes::SimNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("sim_node: %s", e.what());
    return 1;
  }
  return 0;
}
