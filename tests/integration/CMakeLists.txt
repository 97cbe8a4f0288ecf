# Multi-process tests: lungstream-server and lungstream-client over Cyclone DDS
# on the loopback-only profile (deploy/dds/loopback.xml), a domain per test.
# They run one at a time (RUN_SERIAL): each starts a server that uses a core.
add_executable(lungstream_integration_tests streaming_test.cpp client_cli_test.cpp breathing_test.cpp
  presentation_test.cpp)
target_link_libraries(lungstream_integration_tests
  PRIVATE lungstream_test_support lungstream::pv nlohmann_json::nlohmann_json GTest::gtest_main
          lungstream::warnings)
target_compile_definitions(lungstream_integration_tests PRIVATE
  LUNGSTREAM_SERVER_BIN="$<TARGET_FILE:lungstream-server>"
  LUNGSTREAM_CLIENT_BIN="$<TARGET_FILE:lungstream-client>"
  LUNGSTREAM_BREATH_BIN="$<TARGET_FILE:lungstream-breath>"
  LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml"
  LUNGSTREAM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
add_dependencies(lungstream_integration_tests lungstream-server lungstream-client lungstream-breath)
gtest_discover_tests(lungstream_integration_tests TEST_LIST lungstream_integration_TESTS
  DISCOVERY_TIMEOUT 60
  PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 LABELS integration)
