# lungstream-client: the headless reference client (stats, JSON summary, PLY recording).
add_executable(lungstream-client main.cpp ply_writer.cpp trace_csv.cpp)
target_link_libraries(lungstream-client
  PRIVATE lungstream::sdk lungstream::cli nlohmann_json::nlohmann_json spdlog::spdlog
          lungstream::warnings)
target_sources(lungstream-client PRIVATE world_registration.cpp)  # --register-fiducials
target_sources(lungstream-client PRIVATE marker_replay.cpp)  # --marker-poses
target_sources(lungstream-client PRIVATE display_loop.cpp)  # --present-hz
target_sources(lungstream-client PRIVATE clock_report.cpp)  # --clock-offset-ms, the clock estimate
