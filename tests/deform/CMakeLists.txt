add_executable(lungstream_deform_tests deform_test.cpp)
target_link_libraries(lungstream_deform_tests
  PRIVATE lungstream::deform lungstream::pv GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_deform_tests LABELS deform)
