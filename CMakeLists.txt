cmake_minimum_required(VERSION 3.10)
project(e2dc CXX C)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(E2DC_NATIVE "Compile for this machine's CPU (-march=native)" ON)
set(E2DC_OPT_FLAGS -O3)
# What code compiled against the core's headers must share with it (cmake/e2dc-extras.cmake.in):
# Eigen's alignment, and so its allocator, follows the instruction set.
set(E2DC_ABI_FLAGS)
if(E2DC_NATIVE)
  list(APPEND E2DC_OPT_FLAGS -march=native)
  list(APPEND E2DC_ABI_FLAGS -march=native)
endif()
# Eigen packs GEMM blocks on the stack below this size instead of the heap, which keeps a
# single-threaded update free of allocations (the blocks of the 16384-row products are ~1.3 MB).
set(E2DC_EIGEN_DEFINITIONS EIGEN_STACK_ALLOCATION_LIMIT=4194304)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto: HMAC-SHA256 and random bytes (util/hmac.h)
# Box2D 2.4 (Debian's libbox2d-dev ships its CMake config): the bipedal walker tasks. Private to
# the core: no public header includes it.
find_package(box2d 2.4 REQUIRED)
# oneDNN (Debian's libdnnl-dev, OpenMP runtime): the float learner's matrix products. Found by
# header and library: Debian's dnnl CMake config insists on OpenCL headers the CPU build never uses.
find_path(E2DC_DNNL_INCLUDE oneapi/dnnl/dnnl.hpp REQUIRED)
find_library(E2DC_DNNL_LIBRARY dnnl REQUIRED)

# ROS is optional for the core: without catkin only the core, tools, tests and benchmarks build.
find_package(catkin QUIET COMPONENTS roscpp std_msgs geometry_msgs tf2 tf2_ros message_generation
             diagnostic_updater dynamic_reconfigure visualization_msgs)
set(E2DC_WITH_ROS ${catkin_FOUND})

if(E2DC_WITH_ROS)
  file(GLOB E2DC_MSGS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
  file(GLOB E2DC_SRVS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/srv ${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv)
  if(E2DC_MSGS)
    add_message_files(FILES ${E2DC_MSGS})
  endif()
  if(E2DC_SRVS)
    add_service_files(FILES ${E2DC_SRVS})
  endif()
  if(E2DC_MSGS OR E2DC_SRVS)
    generate_messages(DEPENDENCIES std_msgs geometry_msgs)
  endif()
  # The agent's run-time knobs (cfg/Agent.cfg -> e2dc/AgentConfig.h); before catkin_package.
  generate_dynamic_reconfigure_options(cfg/Agent.cfg)
  catkin_package(INCLUDE_DIRS include LIBRARIES e2dc_core
                 CATKIN_DEPENDS roscpp std_msgs geometry_msgs tf2 tf2_ros message_runtime
                                diagnostic_updater dynamic_reconfigure visualization_msgs
                 CFG_EXTRAS e2dc-extras.cmake)
  include(cmake/bind_to_ros_ip.cmake)
  set(E2DC_BIN_DIR ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  # The core finds its models beside its library, in <prefix>/share/e2dc/models (sim/task.h): in
  # the devel space that is a link to the source tree's.
  file(MAKE_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/models
       ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/models SYMBOLIC)
else()
  set(E2DC_BIN_DIR ${CMAKE_BINARY_DIR}/bin)
endif()

# ---------------------------------------------------------------------------------------------
# The ROS-free core: Eigen, MuJoCo, Box2D and oneDNN only. No catkin include directory reaches it.
file(GLOB E2DC_CORE_SOURCES CONFIGURE_DEPENDS
     src/util/*.cpp src/nn/*.cpp src/rl/*.cpp src/sim/*.cpp src/train/*.cpp)
add_library(e2dc_core ${E2DC_CORE_SOURCES})
target_include_directories(e2dc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(e2dc_core SYSTEM PRIVATE ${E2DC_DNNL_INCLUDE})
target_link_libraries(e2dc_core PUBLIC Eigen3::Eigen mujoco::mujoco OpenMP::OpenMP_CXX Threads::Threads
                      PRIVATE ${E2DC_DNNL_LIBRARY} ${CMAKE_DL_LIBS} OpenSSL::Crypto box2d::box2d)
target_compile_options(e2dc_core PUBLIC ${E2DC_OPT_FLAGS} -Wall -Wextra -Wno-maybe-uninitialized)
# E2DC_MODEL_DIR: the source tree's models, where no share/e2dc/models is found beside the library.
target_compile_definitions(e2dc_core PUBLIC
  ${E2DC_EIGEN_DEFINITIONS}
  E2DC_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
set_target_properties(e2dc_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# What a tool was built from (e2dc_train --build-info): the commit, regenerated at every build,
# and the compiler, build type and flags. The study's run markers record it.
execute_process(COMMAND ${CMAKE_CXX_COMPILER} --version OUTPUT_VARIABLE E2DC_CXX_VERSION
                OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REGEX REPLACE "\n.*" "" E2DC_CXX_VERSION "${E2DC_CXX_VERSION}")
string(TOUPPER "${CMAKE_BUILD_TYPE}" E2DC_BUILD_TYPE_UPPER)
string(REPLACE ";" " " E2DC_OPT_FLAGS_TEXT "${E2DC_OPT_FLAGS}")
file(STRINGS ${E2DC_DNNL_INCLUDE}/oneapi/dnnl/dnnl_version.h E2DC_DNNL_VERSION_LINES
     REGEX "#define DNNL_VERSION_(MAJOR|MINOR|PATCH) ")
string(REGEX REPLACE "[^0-9;]" "" E2DC_DNNL_VERSION "${E2DC_DNNL_VERSION_LINES}")
string(REPLACE ";" "." E2DC_DNNL_VERSION "${E2DC_DNNL_VERSION}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/e2dc_build_settings.txt
     "build_type: ${CMAKE_BUILD_TYPE}\ncompiler: ${E2DC_CXX_VERSION}\n"
     "flags: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${E2DC_BUILD_TYPE_UPPER}} ${E2DC_OPT_FLAGS_TEXT}\n"
     "eigen: ${Eigen3_VERSION}\nonednn: ${E2DC_DNNL_VERSION}\n")
set(E2DC_BUILD_INFO_CPP ${CMAKE_CURRENT_BINARY_DIR}/e2dc_build_info.cpp)
add_custom_target(e2dc_build_info_source
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${E2DC_BUILD_INFO_CPP}
          -DSETTINGS_FILE=${CMAKE_CURRENT_BINARY_DIR}/e2dc_build_settings.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${E2DC_BUILD_INFO_CPP} VERBATIM
  COMMENT "e2dc: build info")
add_library(e2dc_build_info STATIC ${E2DC_BUILD_INFO_CPP})
add_dependencies(e2dc_build_info e2dc_build_info_source)

# Command-line tools built on the core.
file(GLOB E2DC_TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*_main.cpp)
set(E2DC_TOOLS)
foreach(src ${E2DC_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_main$" "" name ${name})
  add_executable(e2dc_${name} ${src})
  target_link_libraries(e2dc_${name} e2dc_core e2dc_build_info)
  set_target_properties(e2dc_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${E2DC_BIN_DIR})
  list(APPEND E2DC_TOOLS e2dc_${name})
endforeach()

# The install space (catkin_make install; scripts/install_space_test.sh checks it): the core and
# its headers for other packages (cmake/e2dc-extras.cmake.in), the tools beside the nodes, and the
# models the core reads at run time from share/e2dc/models.
if(E2DC_WITH_ROS)
  install(TARGETS e2dc_core
          ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
          LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
          RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
  install(TARGETS ${E2DC_TOOLS} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(PROGRAMS scripts/plot_dist_match.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(DIRECTORY include/e2dc/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION}/e2dc)
  install(DIRECTORY models DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
  install(FILES LICENSE DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()

# Benchmarks (make bench).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB E2DC_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
  if(E2DC_BENCH_SOURCES)
    add_executable(e2dc_bench ${E2DC_BENCH_SOURCES})
    target_link_libraries(e2dc_bench e2dc_core benchmark::benchmark)
    set_target_properties(e2dc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${E2DC_BIN_DIR})
  endif()
endif()

# The ROS node layer.
option(E2DC_NODES "Build the ROS nodes" ON)
if(E2DC_WITH_ROS AND E2DC_NODES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/nodes/CMakeLists.txt)
  add_subdirectory(src/nodes)
endif()

# ---------------------------------------------------------------------------------------------
# Unit tests: plain gtest for the core (one file per source), rostest for what crosses ROS.
if(E2DC_WITH_ROS AND CATKIN_ENABLE_TESTING)
  file(GLOB E2DC_UNIT_TESTS CONFIGURE_DEPENDS test/unit/*_test.cpp)
  # Tests that go through the nodes' message conversions (src/nodes/conversions.h) as the nodes
  # do; messages are plain structs, so they need the node library but no ROS master.
  set(E2DC_NODE_UNIT_TESTS authentication_test conversions_test scene_markers_test)
  foreach(src ${E2DC_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    list(FIND E2DC_NODE_UNIT_TESTS ${name} through_nodes)
    if(through_nodes GREATER -1 AND NOT TARGET e2dc_nodes)
      continue()
    endif()
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} TIMEOUT 900)
    target_link_libraries(${name} e2dc_core GTest::gtest_main)
    if(through_nodes GREATER -1)
      target_link_libraries(${name} e2dc_nodes)
    endif()
    target_compile_definitions(${name} PRIVATE E2DC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
  # Task libraries, loaded as the programs load a `task_library`: the downstream example's task
  # (test/downstream) and two that the registry must refuse (one registers nothing, one a taken
  # name). Built with the tests only.
  add_library(e2dc_test_downstream_tasks MODULE EXCLUDE_FROM_ALL
              test/downstream/e2dc_downstream_test/src/double_integrator_task.cpp)
  add_library(e2dc_test_empty_task_library MODULE EXCLUDE_FROM_ALL
              test/unit/task_library/bad_task_library.cpp)
  add_library(e2dc_test_taken_task_library MODULE EXCLUDE_FROM_ALL
              test/unit/task_library/bad_task_library.cpp)
  target_compile_definitions(e2dc_test_taken_task_library PRIVATE E2DC_BAD_LIBRARY_TAKEN)
  foreach(lib e2dc_test_downstream_tasks e2dc_test_empty_task_library e2dc_test_taken_task_library)
    target_link_libraries(${lib} e2dc_core)
  endforeach()
  foreach(t task_registry_test trainer_test)
    add_dependencies(${t} e2dc_test_downstream_tasks e2dc_test_empty_task_library
                     e2dc_test_taken_task_library)
    target_compile_definitions(${t} PRIVATE
      E2DC_DOWNSTREAM_TASKS="$<TARGET_FILE:e2dc_test_downstream_tasks>"
      E2DC_EMPTY_TASK_LIBRARY="$<TARGET_FILE:e2dc_test_empty_task_library>"
      E2DC_TAKEN_TASK_LIBRARY="$<TARGET_FILE:e2dc_test_taken_task_library>")
  endforeach()
  option(E2DC_ROS_TESTS "Build the rostest integration checks" ON)
  if(E2DC_ROS_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/CMakeLists.txt)
    add_subdirectory(test/ros)
  endif()
endif()
