# lungstream-server's tests. Pure logic (scheduler on a fake clock, config
# precedence, --pv-fit, histograms, the frame pipeline on CPU and Vulkan) in
# lungstream_server_tests; everything
# that reads bytes from the network (control messages, HTTP requests) in
# lungstream_server_untrusted_tests, which CI runs again under ASan/UBSan; the
# real binary over real Cyclone DDS on the loopback profile in
# lungstream_server_process_tests (each test its own domain, 101-139).
add_executable(lungstream_server_tests
  scheduler_test.cpp config_test.cpp pv_fit_test.cpp latency_histogram_test.cpp
  stop_signal_test.cpp frame_pipeline_test.cpp keyframe_policy_test.cpp server_stats_test.cpp
  participant_ledger_test.cpp readiness_test.cpp patient_refit_test.cpp)
target_link_libraries(lungstream_server_tests
  PRIVATE lungstream_server_core GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_server_tests
  PRIVATE LUNGSTREAM_EXAMPLE_CONFIG="${PROJECT_SOURCE_DIR}/deploy/lungstream-server.toml")
lungstream_discover_tests(lungstream_server_tests LABELS server)

add_executable(lungstream_server_untrusted_tests
  control_test.cpp http_endpoint_test.cpp metrics_registry_test.cpp status_board_test.cpp
  breathing_test.cpp time_answers_test.cpp)
target_link_libraries(lungstream_server_untrusted_tests
  PRIVATE lungstream_server_core GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_server_untrusted_tests LABELS server untrusted)

# A headset that stops reading, in a process of its own (server_process_test).
add_executable(lungstream_stalled_reader stalled_reader.cpp)
target_link_libraries(lungstream_stalled_reader PRIVATE lungstream::proto lungstream::warnings)

add_executable(lungstream_server_process_tests server_process_test.cpp)
target_link_libraries(lungstream_server_process_tests
  PRIVATE lungstream_server_core GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_server_process_tests PRIVATE
  LUNGSTREAM_SERVER_BINARY="$<TARGET_FILE:lungstream-server>"
  LUNGSTREAM_STALLED_READER="$<TARGET_FILE:lungstream_stalled_reader>"
  LUNGSTREAM_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml")
add_dependencies(lungstream_server_process_tests lungstream-server lungstream_stalled_reader)
lungstream_discover_tests(lungstream_server_process_tests LABELS server)

# `--target lungstream_server_tests` builds every server test and the program.
add_dependencies(lungstream_server_tests lungstream_server_untrusted_tests
                 lungstream_server_process_tests)
