add_executable(lungstream_mesh_tests builtin_lung_test.cpp)
target_link_libraries(lungstream_mesh_tests PRIVATE lungstream::mesh GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_mesh_tests LABELS mesh)

# Loading files: the code that reads untrusted input, run under the sanitizers.
add_executable(lungstream_mesh_load_tests load_test.cpp)
target_link_libraries(lungstream_mesh_load_tests PRIVATE lungstream::mesh GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_mesh_load_tests LABELS mesh untrusted)

# Hostile files: misnamed, oversized, deeply nested, referring outside their
# folder (the ones that crashed the loader run in a child process).
add_executable(lungstream_mesh_hostile_tests hostile_load_test.cpp)
target_link_libraries(lungstream_mesh_hostile_tests PRIVATE lungstream::mesh GTest::gtest_main lungstream::warnings)
lungstream_discover_tests(lungstream_mesh_hostile_tests LABELS mesh untrusted)

# The program as a user runs it, on broken files too: also under the sanitizers.
add_executable(lungstream_mesh_cli_tests cli_test.cpp)
target_link_libraries(lungstream_mesh_cli_tests PRIVATE
  lungstream::mesh nlohmann_json::nlohmann_json GTest::gtest_main lungstream::warnings)
target_compile_definitions(lungstream_mesh_cli_tests PRIVATE
  LUNGSTREAM_MESH_PROGRAM="$<TARGET_FILE:lungstream-mesh>")
add_dependencies(lungstream_mesh_cli_tests lungstream-mesh)
lungstream_discover_tests(lungstream_mesh_cli_tests LABELS mesh untrusted)
