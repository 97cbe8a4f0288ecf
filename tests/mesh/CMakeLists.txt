add_executable(lungstream_mesh_tests
  builtin_lung_test.cpp)
target_link_libraries(lungstream_mesh_tests PRIVATE lungstream::mesh GTest::gtest_main lungstream::warnings)
gtest_discover_tests(lungstream_mesh_tests PROPERTIES LABELS "mesh")
