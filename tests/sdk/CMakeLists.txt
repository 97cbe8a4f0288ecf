# The client SDK on its own: the frame chain's policy on real coded frames, the
# client over real Cyclone DDS on the loopback profile, the C API, and the
# shared library's dependencies (no Vulkan, no assimp).
add_executable(lungstream_sdk_tests frame_chain_test.cpp)
target_include_directories(lungstream_sdk_tests PRIVATE ${PROJECT_SOURCE_DIR}/clients/sdk/src)
target_link_libraries(lungstream_sdk_tests PRIVATE lungstream::sdk GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_sdk_tests LABELS sdk untrusted)

add_executable(lungstream_sdk_dds_tests client_test.cpp)
target_link_libraries(lungstream_sdk_dds_tests
  PRIVATE lungstream::sdk lungstream_sdk_c GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_sdk_dds_tests
  PRIVATE LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
lungstream_discover_tests(lungstream_sdk_dds_tests LABELS sdk dds untrusted)

# A headset app links the SDK alone: the shared library must not pull in
# Vulkan or assimp.
add_test(NAME lungstream_sdk_links_no_vulkan_or_assimp
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:lungstream_sdk_c>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_dependencies.cmake)
set_tests_properties(lungstream_sdk_links_no_vulkan_or_assimp PROPERTIES LABELS sdk)

# The C header compiles as C and the shared library links from C.
add_executable(lungstream_sdk_c_smoke c_api_smoke.c)
set_target_properties(lungstream_sdk_c_smoke PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(lungstream_sdk_c_smoke PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(lungstream_sdk_c_smoke PRIVATE lungstream_sdk_c)
add_test(NAME lungstream_sdk_c_smoke COMMAND lungstream_sdk_c_smoke)
set_tests_properties(lungstream_sdk_c_smoke PROPERTIES LABELS "sdk;untrusted")
add_dependencies(lungstream_untrusted_tests lungstream_sdk_c_smoke)
