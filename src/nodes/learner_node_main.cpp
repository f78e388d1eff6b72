// learner_node: replay buffer, updates and weight pushes for any number of agents (see README.md).
#include <ros/ros.h>

#include <stdexcept>

#include "learner_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "learner");
  ros::NodeHandle nh, pnh("~");
  try {
    e2dc::nodes::LearnerNode node(nh, pnh);
    node.run();  // trains until shutdown, then writes the final checkpoint
  } catch (const std::exception& e) {
    ROS_FATAL("learner_node: %s", e.what());
    return 1;
  }
  return 0;
}
