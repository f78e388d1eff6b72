// agent_node: the E2DC actor between a simulator and the learner (see docs/ros_interface.md).
#include <ros/ros.h>

#include <stdexcept>

#include "agent_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "agent");
  ros::NodeHandle nh, pnh("~");
  try {
    e2dc::nodes::AgentNode node(nh, pnh);
    ros::spin();  // one thread: decisions and weight swaps never interleave
  } catch (const std::exception& e) {
    ROS_FATAL("agent_node: %s", e.what());
    return 1;
  }
  return 0;
}
