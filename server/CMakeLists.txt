# lungstream-server: one breathing-lung stream over Cyclone DDS (issue 6).
# Everything but main() lives in lungstream_server_core, so the unit tests in
# tests/server link the same code the program runs.
add_library(lungstream_server_core STATIC
  src/config.cpp
  src/pv_fit.cpp
  src/scheduler.cpp
  src/stop_signal.cpp
  src/latency_histogram.cpp
  src/metrics_registry.cpp
  src/http_endpoint.cpp
  src/readiness.cpp
  src/control.cpp
  src/status_board.cpp
  src/time_answers.cpp
  src/time_responder.cpp
  src/control_receiver.cpp
  src/participant_ledger.cpp
  src/participant_audit.cpp
  src/stream_model.cpp
  src/model_fiducials.cpp
  src/keyframe_policy.cpp
  src/frame_pipeline.cpp
  src/stream_publisher.cpp
  src/run_stats.cpp
  src/server_stats.cpp
  src/breath_sample_check.cpp
  src/sensor_clock.cpp
  src/breath_receiver.cpp
  src/replay_feed.cpp
  src/model_continuation.cpp
  src/live_breathing.cpp
  src/patient_refit.cpp
  src/live_source.cpp
  src/breathing_stats.cpp
  src/server.cpp)
add_library(lungstream::server_core ALIAS lungstream_server_core)
target_include_directories(lungstream_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lungstream_server_core
  PUBLIC lungstream::codec lungstream::proto lungstream::vulkan lungstream::patient_options lungstream::cli
         CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE lungstream_sdk_internal lungstream::warnings)  # the SDK reads --fiducials files

add_executable(lungstream-server src/main.cpp)
target_link_libraries(lungstream-server PRIVATE lungstream_server_core lungstream::warnings)
