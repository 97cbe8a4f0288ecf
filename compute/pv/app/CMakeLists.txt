# lungstream-pv: curves, figures, timelines and fits from the command line.
add_library(lungstream_pv_cli STATIC
  patient_options.cpp
  csv.cpp
  curve_plots.cpp
  plot.cpp
  curve_command.cpp
  figure_command.cpp
  timeline_command.cpp
  fit_command.cpp)
target_include_directories(lungstream_pv_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lungstream_pv_cli
  PUBLIC lungstream::pv lungstream::cli CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json
  PRIVATE lungstream::warnings)
if(GNUPLOT_EXECUTABLE)
  target_compile_definitions(lungstream_pv_cli PRIVATE LUNGSTREAM_GNUPLOT="${GNUPLOT_EXECUTABLE}")
endif()

add_executable(lungstream-pv main.cpp)
target_link_libraries(lungstream-pv PRIVATE lungstream_pv_cli lungstream::warnings)
