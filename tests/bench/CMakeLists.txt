# Benchmarks: built with the tests, run by hand (they print tables; no test
# asserts a wall-clock time). Each module's benchmark adds its target below.

# lungstream_deform_benchmark: CPU deformation against memcpy (compute/deform).
add_executable(lungstream_deform_benchmark deform_benchmark.cpp)
target_link_libraries(lungstream_deform_benchmark PRIVATE
  lungstream::deform benchmark::benchmark lungstream::warnings)
add_subdirectory(lungstream_bench)

# lungstream_registration_benchmark: fiducial registration and ICP (clients/sdk).
add_executable(lungstream_registration_benchmark registration_benchmark.cpp)
target_include_directories(lungstream_registration_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests/registration)
target_link_libraries(lungstream_registration_benchmark PRIVATE
  lungstream_sdk_internal lungstream::mesh Eigen3::Eigen benchmark::benchmark lungstream::warnings)
