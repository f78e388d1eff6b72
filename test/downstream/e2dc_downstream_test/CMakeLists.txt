# A package outside e2dc that uses its core the way catkin exports it: the include directories and
# ${catkin_LIBRARIES}, which carry e2dc_core and its public dependencies (cmake/e2dc-extras.cmake.in).
cmake_minimum_required(VERSION 3.10)
project(e2dc_downstream_test)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS e2dc)
catkin_package()

include_directories(${catkin_INCLUDE_DIRS})
add_executable(e2dc_downstream_test src/downstream_test.cpp)
target_link_libraries(e2dc_downstream_test ${catkin_LIBRARIES})
