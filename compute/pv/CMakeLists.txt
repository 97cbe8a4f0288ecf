# lungstream::pv: the breathing model (Eigen only), and the measured breathing
# traces that can drive it instead (reading them is its only I/O).
add_library(lungstream_pv
  src/parameters.cpp
  src/damping.cpp
  src/particle.cpp
  src/pressure.cpp
  src/timeline.cpp
  src/presets.cpp
  src/nelder_mead.cpp
  src/fit.cpp
  src/trace_breaths.cpp
  src/breath_trace_csv.cpp
  src/breath_turning_points.cpp
  src/breath_tracker.cpp)
add_library(lungstream::pv ALIAS lungstream_pv)
target_include_directories(lungstream_pv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_pv PUBLIC lungstream::core PRIVATE Eigen3::Eigen lungstream::warnings)

add_subdirectory(options)
add_subdirectory(app)
