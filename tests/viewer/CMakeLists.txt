# lungstream-view as a user runs it, on lavapipe: renders checked against the
# CPU's silhouette of the same camera, and its refusals (untrusted: bad flags
# and mesh files, run under the sanitizers).
find_package(PNG REQUIRED)
add_library(lungstream_viewer_test_support STATIC viewer_run.cpp)
target_include_directories(lungstream_viewer_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/tests/mesh)
target_link_libraries(lungstream_viewer_test_support PUBLIC lungstream::mesh GTest::gtest PNG::PNG
                      PRIVATE lungstream::warnings)
target_compile_definitions(lungstream_viewer_test_support PRIVATE
  LUNGSTREAM_VIEW_PROGRAM="$<TARGET_FILE:lungstream-view>")
add_dependencies(lungstream_viewer_test_support lungstream-view)

add_executable(lungstream_viewer_render_tests render_test.cpp)
target_link_libraries(lungstream_viewer_render_tests PRIVATE lungstream_viewer_test_support GTest::gtest_main
                      lungstream::warnings)
lungstream_discover_tests(lungstream_viewer_render_tests LABELS viewer vulkan)

# The window under Xvfb (xvfb-run), and without a display.
add_executable(lungstream_viewer_window_tests window_test.cpp)
target_link_libraries(lungstream_viewer_window_tests PRIVATE lungstream_viewer_test_support GTest::gtest_main
                      lungstream::warnings)
lungstream_discover_tests(lungstream_viewer_window_tests LABELS viewer vulkan)

add_executable(lungstream_viewer_cli_tests cli_test.cpp)
target_link_libraries(lungstream_viewer_cli_tests PRIVATE lungstream_viewer_test_support GTest::gtest_main
                      lungstream::warnings)
lungstream_discover_tests(lungstream_viewer_cli_tests LABELS viewer untrusted)

# A live stream: lungstream-server and the viewer as processes over loopback
# DDS (domains 190-191), one test at a time (each starts a server).
add_executable(lungstream_viewer_stream_tests stream_test.cpp)
target_link_libraries(lungstream_viewer_stream_tests PRIVATE lungstream_viewer_test_support lungstream_test_support
                      nlohmann_json::nlohmann_json GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_viewer_stream_tests PRIVATE
  LUNGSTREAM_VIEW_PROGRAM="$<TARGET_FILE:lungstream-view>"
  LUNGSTREAM_SERVER_BIN="$<TARGET_FILE:lungstream-server>"
  LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml"
  LUNGSTREAM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
add_dependencies(lungstream_viewer_stream_tests lungstream-view lungstream-server)
lungstream_discover_tests(lungstream_viewer_stream_tests LABELS viewer dds)

# A lost device is one error line: the wrapper main() runs every mode through,
# compiled from the viewer's own source (lavapipe cannot lose its device).
add_executable(lungstream_viewer_device_loss_tests device_loss_test.cpp
               ${PROJECT_SOURCE_DIR}/clients/viewer/vulkan_errors.cpp)
target_include_directories(lungstream_viewer_device_loss_tests PRIVATE ${PROJECT_SOURCE_DIR}/clients/viewer)
target_link_libraries(lungstream_viewer_device_loss_tests PRIVATE lungstream::cli Vulkan::Vulkan spdlog::spdlog
                      GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_viewer_device_loss_tests LABELS viewer)
