# The LD_PRELOAD shim that binds every socket a node opens on "any address" to its ROS address
# (src/tools/bind_to_ros_ip.c; docs/security.md, "Listening sockets"), and the environment hook
# that gives a sourced workspace a loopback ROS_IP and ROS_MASTER_URI by default. Included by
# CMakeLists.txt after catkin_package().
#
# The library goes where catkin puts the package's executables (lib/e2dc in the devel and install
# spaces), so that the launch files find it with $(find e2dc)/libe2dc_bind_to_ros_ip.so, which
# roslaunch resolves in the package's lib folder of the first workspace that has one.
add_library(e2dc_bind_to_ros_ip SHARED ${CMAKE_CURRENT_SOURCE_DIR}/src/tools/bind_to_ros_ip.c)
target_compile_options(e2dc_bind_to_ros_ip PRIVATE -Wall -Wextra)
# libc only: it is preloaded into every node, C++ or Python, and must pull in nothing else.
target_link_libraries(e2dc_bind_to_ros_ip PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(e2dc_bind_to_ros_ip PROPERTIES
  LINKER_LANGUAGE C
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
# Executable in the install space too: roslaunch's $(find e2dc)/FILE takes a file of lib/e2dc only
# when it is executable, and Debian's CMake installs shared libraries without the x bits.
install(TARGETS e2dc_bind_to_ros_ip LIBRARY DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
        PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                    WORLD_READ WORLD_EXECUTE)

catkin_add_env_hooks(50.e2dc_ros_network SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)
