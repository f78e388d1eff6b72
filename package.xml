<?xml version="1.0"?>
<package format="2">
  <name>e2dc</name>
  <version>0.1.0</version>
  <description>
    E2DC (Exploration with Multi-Sample Target Values for Distributional RL, ICML 2022) for ROS:
    distributional SAC with twin IQN quantile critics, multi-sample target values and UCB candidate
    selection, on a ROS-free C++ core, with MuJoCo 2.2 simulator, agent and learner nodes.
  </description>
  <maintainer email="e2dc@example.org">e2dc developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>visualization_msgs</depend>
  <depend>eigen</depend>
  <depend>mujoco</depend>
  <depend>libdnnl-dev</depend>  <!-- oneDNN, the Debian package (scripts/install_deps.sh) -->
  <depend>libbox2d-dev</depend>  <!-- Box2D 2.4, the Debian package: the bipedal walker tasks -->
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rviz</exec_depend>  <!-- launch/*.launch rviz:=true -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>xvfb</test_depend>  <!-- the RViz test's display -->
  <test_depend>imagemagick</test_depend>  <!-- its screenshots -->
</package>
