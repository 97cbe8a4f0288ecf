# lungstream-register: the SDK's registration from the command line. It links
# the mesh library for `surface --mesh SOURCE` (a tool, not the SDK).
add_executable(lungstream-register
  main.cpp
  transform_json.cpp
  transform_file.cpp
  fiducials_command.cpp
  point_cloud.cpp
  surface_command.cpp)
target_link_libraries(lungstream-register PRIVATE
  lungstream_sdk_internal lungstream::mesh lungstream::cli
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json lungstream::warnings)
