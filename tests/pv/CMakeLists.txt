add_executable(lungstream_pv_tests pv_model_test.cpp)
target_link_libraries(lungstream_pv_tests PRIVATE lungstream::pv GTest::gtest_main lungstream::warnings)
gtest_discover_tests(lungstream_pv_tests PROPERTIES LABELS "pv")
