# lungstream-bench: one program, one file per subcommand (codec; deform and
# others join as add_*_command in their own files).
add_executable(lungstream-bench main.cpp codec_command.cpp deform_command.cpp stream_command.cpp
  loopback_capture.cpp draco_reference.cpp memory_floor.cpp join_floor.cpp)
target_link_libraries(lungstream-bench PRIVATE
  lungstream::codec lungstream::deform lungstream::vulkan lungstream::mesh lungstream::pv lungstream::cli
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json zstd::libzstd_shared draco::draco
  lungstream_test_support lungstream::warnings)
# The stream benchmark runs the real programs (and, with --security, tcpdump).
find_program(LUNGSTREAM_BENCH_TCPDUMP tcpdump PATHS /usr/sbin /usr/bin)
if(NOT LUNGSTREAM_BENCH_TCPDUMP)
  set(LUNGSTREAM_BENCH_TCPDUMP /usr/bin/tcpdump)  # --security says it is missing
endif()
target_compile_definitions(lungstream-bench PRIVATE
  LUNGSTREAM_SERVER_BIN="$<TARGET_FILE:lungstream-server>"
  LUNGSTREAM_CLIENT_BIN="$<TARGET_FILE:lungstream-client>"
  LUNGSTREAM_LOOPBACK_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml"
  LUNGSTREAM_MAKE_PKI="${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh"
  LUNGSTREAM_TCPDUMP="${LUNGSTREAM_BENCH_TCPDUMP}")
add_dependencies(lungstream-bench lungstream-server lungstream-client)
# present: sample() on the SDK's presenter, past the public API.
target_sources(lungstream-bench PRIVATE present_command.cpp)
target_include_directories(lungstream-bench PRIVATE ${PROJECT_SOURCE_DIR}/clients/sdk/src)
target_link_libraries(lungstream-bench PRIVATE lungstream_sdk_internal)
