add_executable(lungstream_pv_tests
  curves_test.cpp
  literal_reading_test.cpp
  validation_test.cpp
  timeline_test.cpp
  default_breathing_test.cpp
  fit_test.cpp)
target_link_libraries(lungstream_pv_tests PRIVATE lungstream::pv GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_pv_tests LABELS pv)

# The program as a user runs it. The fit and CSV tests read hostile files, so
# they also run under the sanitizers (label `untrusted`).
add_executable(lungstream_pv_cli_tests cli_test.cpp)
target_link_libraries(lungstream_pv_cli_tests
  PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json lungstream::warnings)
target_compile_definitions(lungstream_pv_cli_tests
  PRIVATE LUNGSTREAM_PV_BIN="$<TARGET_FILE:lungstream-pv>")
add_dependencies(lungstream_pv_cli_tests lungstream-pv)
lungstream_discover_tests(lungstream_pv_cli_tests LABELS pv untrusted)

# Measured breathing: the trace reader and the tracker read files and sensor
# samples from outside, so they also run under the sanitizers.
add_executable(lungstream_pv_breath_tests
  breath_trace_csv_test.cpp
  breath_tracker_test.cpp
  breath_recorded_trace_test.cpp)
target_link_libraries(lungstream_pv_breath_tests
  PRIVATE lungstream::pv GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_pv_breath_tests LABELS pv untrusted)

# lungstream-pv track on files it is handed (label `untrusted`, as the CLI tests).
add_executable(lungstream_pv_track_cli_tests breath_track_cli_test.cpp)
target_link_libraries(lungstream_pv_track_cli_tests
  PRIVATE lungstream::pv GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_pv_track_cli_tests
  PRIVATE LUNGSTREAM_PV_BIN="$<TARGET_FILE:lungstream-pv>")
add_dependencies(lungstream_pv_track_cli_tests lungstream-pv)
lungstream_discover_tests(lungstream_pv_track_cli_tests LABELS pv untrusted)
