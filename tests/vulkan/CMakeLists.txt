# The Vulkan path on whatever device the machine has (lavapipe in CI).
add_executable(lungstream_vulkan_tests gpu_deformer_test.cpp vulkan_deformer_test.cpp)
target_link_libraries(lungstream_vulkan_tests PRIVATE lungstream::vulkan lungstream::codec GTest::gtest_main lungstream::warnings)
# The error-conversion test includes the module's internal check.h.
target_link_libraries(lungstream_vulkan_tests PRIVATE Vulkan::Headers)
lungstream_discover_tests(lungstream_vulkan_tests LABELS vulkan)
