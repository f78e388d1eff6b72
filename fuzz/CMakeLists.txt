# The libFuzzer targets (make fuzz, scripts/fuzz.sh): a build of its own with clang++, ASan and
# UBSan, next to the catkin build (gcc). Only the core sources the readers need are compiled
# (src/util, src/nn, src/rl): no MuJoCo, no ROS except for the message target.
#   cmake -S fuzz -B build/.ws/fuzz-build -DCMAKE_CXX_COMPILER=clang++ [-DE2DC_WS=build/.ws]
cmake_minimum_required(VERSION 3.18)
project(e2dc_fuzz CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzzers need clang++ (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
get_filename_component(E2DC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(E2DC_WS ${E2DC_ROOT}/build/.ws CACHE PATH "catkin workspace whose devel/include holds e2dc's messages")

set(E2DC_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined)
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer ${E2DC_SANITIZE}")
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer ${E2DC_SANITIZE})
string(REPLACE ";" " " CMAKE_REQUIRED_FLAGS "${CMAKE_REQUIRED_FLAGS}")
check_cxx_source_compiles(
  "#include <cstdint>
   #include <cstddef>
   extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }"
  E2DC_CAN_LINK_FUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT E2DC_CAN_LINK_FUZZER)
  message(FATAL_ERROR "clang++ cannot link -fsanitize=fuzzer,address,undefined: the runtimes "
                      "come from libclang-rt-14-dev (scripts/install_deps.sh, make deps)")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)
find_path(E2DC_DNNL_INCLUDE oneapi/dnnl/dnnl.hpp REQUIRED)
find_library(E2DC_DNNL_LIBRARY dnnl REQUIRED)

# OpenMP: clang's runtime (libomp) is not among install_deps.sh's packages, and the readers need
# no threads. Compile without -fopenmp (the pragmas are ignored: serial loops), declare the omp_*
# functions the core calls in serial_omp/omp.h and link them from GCC's libgomp, the runtime
# Debian's oneDNN uses anyway.
execute_process(COMMAND gcc -print-file-name=libgomp.so OUTPUT_VARIABLE E2DC_GOMP_LIBRARY
                OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT EXISTS "${E2DC_GOMP_LIBRARY}")
  message(FATAL_ERROR "GCC's libgomp.so not found (gcc -print-file-name=libgomp.so gave "
                      "'${E2DC_GOMP_LIBRARY}'): install build-essential")
endif()

add_compile_options(-g -O1 -fno-omit-frame-pointer ${E2DC_SANITIZE} -Wall -Wno-unknown-pragmas)
add_link_options(${E2DC_SANITIZE})

file(GLOB E2DC_READER_SOURCES CONFIGURE_DEPENDS
     ${E2DC_ROOT}/src/util/*.cpp ${E2DC_ROOT}/src/nn/*.cpp ${E2DC_ROOT}/src/rl/*.cpp)
add_library(e2dc_fuzz_core STATIC ${E2DC_READER_SOURCES})
target_compile_options(e2dc_fuzz_core PRIVATE -fsanitize=fuzzer-no-link)
target_include_directories(e2dc_fuzz_core PUBLIC ${E2DC_ROOT}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(e2dc_fuzz_core SYSTEM PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/serial_omp)
target_include_directories(e2dc_fuzz_core SYSTEM PRIVATE ${E2DC_DNNL_INCLUDE})
target_compile_definitions(e2dc_fuzz_core PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=4194304
                           E2DC_MODEL_DIR="${E2DC_ROOT}/models")
target_link_libraries(e2dc_fuzz_core PUBLIC Eigen3::Eigen Threads::Threads ${E2DC_GOMP_LIBRARY}
                      PRIVATE ${E2DC_DNNL_LIBRARY} OpenSSL::Crypto)

function(e2dc_fuzzer name)
  add_executable(${name}_fuzzer ${name}_fuzzer.cpp ${ARGN})
  target_compile_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name}_fuzzer e2dc_fuzz_core)
endfunction()

e2dc_fuzzer(checkpoint)
e2dc_fuzzer(weights)
e2dc_fuzzer(flat_yaml)

# The message target: the generated headers of a catkin build, ROS's serialization library, the
# nodes' conversions.cpp and the core's train/transition.cpp compiled in.
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds e2dc_fuzz_core)
set(E2DC_MSG_INCLUDE ${E2DC_WS}/devel/include)
if(EXISTS ${E2DC_MSG_INCLUDE}/e2dc/SetWeights.h AND EXISTS ${E2DC_MSG_INCLUDE}/e2dc/Transition.h)
  find_library(E2DC_ROS_SERIALIZATION roscpp_serialization REQUIRED)
  find_library(E2DC_ROS_TIME rostime REQUIRED)
  find_library(E2DC_ROS_COMMON cpp_common REQUIRED)
  set(E2DC_ROS_LIBS ${E2DC_ROS_SERIALIZATION} ${E2DC_ROS_TIME} ${E2DC_ROS_COMMON})
  e2dc_fuzzer(messages ${E2DC_ROOT}/src/nodes/conversions.cpp ${E2DC_ROOT}/src/train/transition.cpp)
  target_include_directories(messages_fuzzer PRIVATE ${E2DC_ROOT}/src/nodes)
  target_include_directories(messages_fuzzer SYSTEM PRIVATE ${E2DC_MSG_INCLUDE})
  target_link_libraries(messages_fuzzer ${E2DC_ROS_LIBS})
  target_sources(make_seeds PRIVATE ${E2DC_ROOT}/src/nodes/conversions.cpp)
  target_include_directories(make_seeds PRIVATE ${E2DC_ROOT}/src/nodes)
  target_include_directories(make_seeds SYSTEM PRIVATE ${E2DC_MSG_INCLUDE})
  target_compile_definitions(make_seeds PRIVATE E2DC_FUZZ_MESSAGES)
  target_link_libraries(make_seeds ${E2DC_ROS_LIBS})
else()
  message(STATUS "e2dc fuzz: no generated messages in ${E2DC_MSG_INCLUDE} (make build first): "
                 "messages_fuzzer is not built")
endif()
