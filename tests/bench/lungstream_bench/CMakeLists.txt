# lungstream-bench: one program, one file per subcommand (codec; deform and
# others join as add_*_command in their own files).
add_executable(lungstream-bench main.cpp codec_command.cpp deform_command.cpp draco_reference.cpp)
target_link_libraries(lungstream-bench PRIVATE
  lungstream::codec lungstream::deform lungstream::vulkan lungstream::mesh lungstream::pv lungstream::cli
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json zstd::libzstd_shared draco::draco
  lungstream::warnings)
