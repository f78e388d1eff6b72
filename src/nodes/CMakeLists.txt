# The ROS node layer: thin translators between ROS and the core. Only this directory sees catkin.
add_library(e2dc_nodes
  params.cpp
  conversions.cpp
  weight_pusher.cpp
  sim_node.cpp
  scene_markers.cpp
  agent_node.cpp
  learner_node.cpp
  learner_node_io.cpp
  learner_diagnostics.cpp
  agent_diagnostics.cpp
  agent_reconfigure.cpp
  sim_diagnostics.cpp)
target_include_directories(e2dc_nodes PUBLIC ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(e2dc_nodes PUBLIC e2dc_core ${catkin_LIBRARIES})
add_dependencies(e2dc_nodes ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
install(TARGETS e2dc_nodes
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

foreach(node sim agent learner)
  add_executable(${node}_node ${node}_node_main.cpp)
  target_link_libraries(${node}_node e2dc_nodes)
  set_target_properties(${node}_node PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  install(TARGETS ${node}_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

# What the simulator node's tf frames and markers cost per step (bench/nodes/, `make bench`).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(e2dc_scene_bench ${PROJECT_SOURCE_DIR}/bench/nodes/scene_bench.cpp)
  target_link_libraries(e2dc_scene_bench e2dc_nodes benchmark::benchmark)
  set_target_properties(e2dc_scene_bench PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

# The Python tools run from the source tree with rosrun (they are executable); installed too.
install(PROGRAMS
  ${PROJECT_SOURCE_DIR}/scripts/cartpole_sim.py
  ${PROJECT_SOURCE_DIR}/scripts/point_mass_sim.py
  ${PROJECT_SOURCE_DIR}/scripts/plot_quantiles.py
  ${PROJECT_SOURCE_DIR}/scripts/quantile_image_node.py
  ${PROJECT_SOURCE_DIR}/scripts/plot_curves.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# The module the Python simulators import, beside them.
install(FILES ${PROJECT_SOURCE_DIR}/scripts/sim_contract.py
        DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/launch ${PROJECT_SOURCE_DIR}/config
        DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
