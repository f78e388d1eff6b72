# A package outside e2dc that uses its core the way catkin exports it: the include directories and
# ${catkin_LIBRARIES}, which carry e2dc_core and its public dependencies (cmake/e2dc-extras.cmake.in).
# It builds a program that links the core, and a task library that e2dc's own programs load
# (task_library) to run its task by name (scripts/install_space_test.sh runs both).
cmake_minimum_required(VERSION 3.10)
project(e2dc_downstream_test)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS e2dc)
catkin_package()

include_directories(${catkin_INCLUDE_DIRS})
add_executable(e2dc_downstream_test src/downstream_test.cpp)
target_link_libraries(e2dc_downstream_test ${catkin_LIBRARIES})

# The task library: registers double_integrator when e2dc_train, e2dc_task_info, e2dc_dist_match
# or a node loads it (task_library: <devel or install>/lib/libe2dc_downstream_tasks.so).
add_library(e2dc_downstream_tasks SHARED src/double_integrator_task.cpp)
target_link_libraries(e2dc_downstream_tasks ${catkin_LIBRARIES})
install(TARGETS e2dc_downstream_tasks LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
