add_executable(lungstream_mesh_tests builtin_lung_test.cpp)
target_link_libraries(lungstream_mesh_tests PRIVATE lungstream::mesh GTest::gtest_main lungstream::warnings)
gtest_discover_tests(lungstream_mesh_tests PROPERTIES LABELS "mesh")

# Loading files: the code that reads untrusted input, run under the sanitizers.
add_executable(lungstream_mesh_load_tests load_test.cpp)
target_link_libraries(lungstream_mesh_load_tests PRIVATE lungstream::mesh GTest::gtest_main lungstream::warnings)
gtest_discover_tests(lungstream_mesh_load_tests PROPERTIES LABELS "mesh;untrusted")
