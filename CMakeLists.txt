cmake_minimum_required(VERSION 3.25)
project(lungstream VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Breathing lung streaming server for AR headsets")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(LUNGSTREAM_BUILD_TESTS "Build the GoogleTest suite and benchmarks" ON)
option(LUNGSTREAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LUNGSTREAM_WERROR "Treat compiler warnings as errors" OFF)
# A headset developer's build: the client SDK, its C library and the headless
# client, with the codec and the wire only (no Vulkan, glslang, assimp or Draco).
option(LUNGSTREAM_SDK_ONLY "Build only the client SDK and the headless client" OFF)
# The renderer needs GLFW, the OpenXR loader and libpng; a server image does not.
option(LUNGSTREAM_BUILD_VIEWER "Build lungstream-view and its tests" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LungstreamWarnings)
include(LungstreamSanitizers)
include(LungstreamTesting)

# Every dependency of the project is found here, once, so a module only links
# what it needs. deploy/install-deps.sh installs all of them on Debian 12.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)  # header-only k-d tree (the SDK's ICP)
find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(zstd REQUIRED)
if(NOT LUNGSTREAM_SDK_ONLY)
  find_package(Vulkan REQUIRED)
  find_package(glslang REQUIRED)
  find_package(assimp REQUIRED)
  find_package(draco REQUIRED)
endif()
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_program(GNUPLOT_EXECUTABLE gnuplot)
if(NOT GNUPLOT_EXECUTABLE)
  message(WARNING "gnuplot not found: the --png options will report that plotting is unavailable")
endif()

# The modules in the order of the data flow (shared/DESIGN.md, "One frame,
# end to end"): the breathing model, the mesh, its deformation (the CPU
# reference, then the GPU and its shaders), the codec, the wire, the server,
# the clients; then the tests of them all. core and cli come first: every
# module and program uses them.
add_subdirectory(compute/core)
add_subdirectory(compute/cli)
if(NOT LUNGSTREAM_SDK_ONLY)
  add_subdirectory(compute/pv)
  add_subdirectory(compute/mesh)
  add_subdirectory(compute/deform)
  add_subdirectory(shaders)
  add_subdirectory(compute/vulkan)
endif()
add_subdirectory(compute/codec)
add_subdirectory(proto)
if(NOT LUNGSTREAM_SDK_ONLY)
  add_subdirectory(server)
endif()
add_subdirectory(clients)

if(LUNGSTREAM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
