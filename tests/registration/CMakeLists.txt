# Registration (clients/sdk, registration.h): paired-point fits and their
# error statistics, fiducial files, tracking. The fiducial inputs are
# untrusted (files, measurements).
add_executable(lungstream_registration_tests fiducials_test.cpp csv_test.cpp tracking_test.cpp)
target_link_libraries(lungstream_registration_tests
  PRIVATE lungstream_sdk_internal Eigen3::Eigen GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_registration_tests LABELS registration untrusted)

if(NOT LUNGSTREAM_SDK_ONLY)
  # ICP on the built-in lung (the mesh library makes the test surface only).
  add_executable(lungstream_registration_icp_tests icp_test.cpp lung_cloud.h)
  target_link_libraries(lungstream_registration_icp_tests
    PRIVATE lungstream_sdk_internal lungstream::mesh Eigen3::Eigen GTest::gtest_main lungstream::warnings)
  lungstream_discover_tests(lungstream_registration_icp_tests LABELS registration)

  # lungstream-register as a user runs it, on broken files too: also under
  # the sanitizers.
  add_executable(lungstream_register_cli_tests register_cli_test.cpp)
  target_include_directories(lungstream_register_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/mesh)
  target_link_libraries(lungstream_register_cli_tests PRIVATE
    lungstream_sdk_internal lungstream::mesh Eigen3::Eigen fmt::fmt-header-only nlohmann_json::nlohmann_json
    GTest::gtest_main lungstream::warnings)
  target_compile_definitions(lungstream_register_cli_tests PRIVATE
    LUNGSTREAM_REGISTER_PROGRAM="$<TARGET_FILE:lungstream-register>")
  add_dependencies(lungstream_register_cli_tests lungstream-register)
  lungstream_discover_tests(lungstream_register_cli_tests LABELS registration untrusted)

  # The server's --fiducials files and the mesh's landmarks it publishes.
  add_executable(lungstream_registration_server_tests server_fiducials_test.cpp)
  target_include_directories(lungstream_registration_server_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/mesh)
  target_link_libraries(lungstream_registration_server_tests
    PRIVATE lungstream_server_core lungstream_sdk_internal GTest::gtest_main lungstream::warnings)
  lungstream_discover_tests(lungstream_registration_server_tests LABELS registration untrusted)
endif()

# ClientStatus.registration over real Cyclone DDS (loopback profile, domain 160).
add_executable(lungstream_registration_dds_tests client_status_test.cpp)
target_include_directories(lungstream_registration_dds_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/sdk)
target_link_libraries(lungstream_registration_dds_tests
  PRIVATE lungstream_sdk_internal GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_registration_dds_tests
  PRIVATE LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
lungstream_discover_tests(lungstream_registration_dds_tests LABELS registration dds untrusted)

if(NOT LUNGSTREAM_SDK_ONLY)
  # lungstream-server --fiducials and lungstream-client --register-fiducials
  # as processes (loopback profile, domain 161), one at a time like the
  # integration tests.
  add_executable(lungstream_registration_process_tests world_registration_test.cpp)
  target_link_libraries(lungstream_registration_process_tests
    PRIVATE lungstream_test_support nlohmann_json::nlohmann_json GTest::gtest_main lungstream::warnings)
  target_compile_definitions(lungstream_registration_process_tests PRIVATE
    LUNGSTREAM_SERVER_BIN="$<TARGET_FILE:lungstream-server>"
    LUNGSTREAM_CLIENT_BIN="$<TARGET_FILE:lungstream-client>"
    LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml"
    LUNGSTREAM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  add_dependencies(lungstream_registration_process_tests lungstream-server lungstream-client)
  gtest_discover_tests(lungstream_registration_process_tests TEST_LIST lungstream_registration_process_TESTS
    DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE TIMEOUT 120 LABELS registration)

  # lungstream-client --marker-poses against the server as processes
  # (loopback profile, domain 197: its own, so not serial).
  add_executable(lungstream_marker_poses_tests marker_poses_test.cpp)
  target_link_libraries(lungstream_marker_poses_tests
    PRIVATE lungstream_test_support GTest::gtest_main lungstream::warnings)
  target_compile_definitions(lungstream_marker_poses_tests PRIVATE
    LUNGSTREAM_SERVER_BIN="$<TARGET_FILE:lungstream-server>"
    LUNGSTREAM_CLIENT_BIN="$<TARGET_FILE:lungstream-client>"
    LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml"
    LUNGSTREAM_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  add_dependencies(lungstream_marker_poses_tests lungstream-server lungstream-client)
  lungstream_discover_tests(lungstream_marker_poses_tests LABELS registration integration untrusted)
endif()
