// learner_node: replay buffer, updates and weight pushes for any number of agents
// (docs/ros_interface.md).
// Exit status: 0 after a clean stop with the final checkpoint written, 1 when the node could not
// start (bad parameters, a checkpoint it may not replace or cannot write), 2 when the final
// checkpoint failed.
#include <ros/ros.h>

#include <stdexcept>

#include "learner_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "learner");
  ros::NodeHandle nh, pnh("~");
  try {
    e2dc::nodes::LearnerNode node(nh, pnh);
    // Trains until shutdown, then writes the final checkpoint: a run whose last state was not
    // saved must not look like a clean stop (exit status 2; the reason is logged).
    if (!node.run()) return 2;
  } catch (const std::exception& e) {
    ROS_FATAL("learner_node: %s", e.what());
    return 1;
  }
  return 0;
}
