# Sourced by this workspace's setup.sh (catkin_add_env_hooks in cmake/bind_to_ros_ip.cmake).
# Loopback unless the user names an address or a master: with ROS_IP in 127/8, rospy programs
# (the master, roslaunch, rostest, rospy nodes) listen on that address only, and every node
# advertises it (docs/security.md, "Listening sockets"). Values the user set are never changed.
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  export ROS_IP=127.0.0.1
fi
if [ -z "${ROS_MASTER_URI:-}" ]; then
  export ROS_MASTER_URI=http://127.0.0.1:11311
fi
# roslaunch and roscore typed in this shell run with the bind shim preloaded, so that the master,
# roslaunch's own server and rosout listen on the ROS address too (the launch files preload it into
# their nodes; roscpp's XML-RPC server and rospy with an address outside 127/8 would otherwise
# listen on every interface). Only these two commands: LD_PRELOAD itself is left alone.
_e2dc_shim="${CATKIN_ENV_HOOK_WORKSPACE:-}/lib/e2dc/libe2dc_bind_to_ros_ip.so"
if [ -f "$_e2dc_shim" ]; then
  eval "roslaunch() { LD_PRELOAD=\"$_e2dc_shim\${LD_PRELOAD:+ \$LD_PRELOAD}\" command roslaunch \"\$@\"; }"
  eval "roscore() { LD_PRELOAD=\"$_e2dc_shim\${LD_PRELOAD:+ \$LD_PRELOAD}\" command roscore \"\$@\"; }"
fi
unset _e2dc_shim
