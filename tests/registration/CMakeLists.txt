# Registration (clients/sdk, registration.h): paired-point fits and their
# error statistics. The fiducial inputs are untrusted (files, measurements).
add_executable(lungstream_registration_tests fiducials_test.cpp)
target_link_libraries(lungstream_registration_tests
  PRIVATE lungstream_sdk_internal Eigen3::Eigen GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_registration_tests LABELS registration untrusted)
