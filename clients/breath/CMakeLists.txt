# lungstream-breath: the reference breathing-sensor gateway (a CSV replayed
# onto lungstream/v1/breath). It publishes to a server, so it links the wire
# (lungstream::proto) and the trace reader (lungstream::pv), not the SDK.
add_executable(lungstream-breath main.cpp breath_publisher.cpp)
target_link_libraries(lungstream-breath
  PRIVATE lungstream::proto lungstream::pv lungstream::cli spdlog::spdlog lungstream::warnings)
