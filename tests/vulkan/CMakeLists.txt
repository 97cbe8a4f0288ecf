# The Vulkan path on whatever device the machine has (lavapipe in CI).
add_executable(lungstream_vulkan_tests gpu_deformer_test.cpp vulkan_deformer_test.cpp)
target_link_libraries(lungstream_vulkan_tests PRIVATE lungstream::vulkan lungstream::codec GTest::gtest_main lungstream::warnings)
# The error-conversion test includes the module's internal check.h.
target_link_libraries(lungstream_vulkan_tests PRIVATE Vulkan::Headers)
lungstream_discover_tests(lungstream_vulkan_tests LABELS vulkan)

# The benchmark as a user runs it, on a small mesh: it must report every key
# and the GPU must agree with the CPU exactly (no timing is asserted).
foreach(deformer cpu vulkan)
  add_test(NAME bench_deform_${deformer}
    COMMAND $<TARGET_FILE:lungstream-bench> deform --vertices 5000 --frames 3 --json -q
            --deformer ${deformer})
  set_tests_properties(bench_deform_${deformer} PROPERTIES LABELS vulkan
    PASS_REGULAR_EXPRESSION "\"bytes_per_frame\":[0-9]+,\"cpu_ratio_to_floor\":([0-9.e+-]+|null),\"deformer\":\"${deformer}\",\"device\":\"[^\"]+\",\"floor_ms\":[0-9.e+-]+,\"frame_ms_median\":[0-9.e+-]+,\"max_rel_error_vs_cpu\":0\\.0,\"pipelined_frame_ms\":[0-9.e+-]+,\"ratio_to_floor\":[0-9.e+-]+,\"vertices\":5000")
endforeach()

# The packed benchmark a GPU machine without our libraries runs
# (tests/bench/gpu-bundle.sh): it must start with only the bundle on the
# library path and still agree with the CPU.
set(_bundle ${CMAKE_CURRENT_BINARY_DIR}/gpu-bundle)
add_test(NAME bench_gpu_bundle
  COMMAND bash -c "bash '${PROJECT_SOURCE_DIR}/tests/bench/gpu-bundle.sh' '${CMAKE_BINARY_DIR}' '${_bundle}' && LD_LIBRARY_PATH='${_bundle}/lib' '${_bundle}/lungstream-bench' deform --vertices 5000 --frames 3 --json -q --deformer vulkan")
set_tests_properties(bench_gpu_bundle PROPERTIES LABELS vulkan
  PASS_REGULAR_EXPRESSION "\"max_rel_error_vs_cpu\":0\\.0,.*\"vertices\":5000")
