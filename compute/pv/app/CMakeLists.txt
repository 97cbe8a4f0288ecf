# lungstream-pv: curves, figures, timelines, fits and trace tracking from the command line.
add_executable(lungstream-pv
  main.cpp
  csv.cpp
  curve_plots.cpp
  plot.cpp
  curve_command.cpp
  figure_command.cpp
  timeline_command.cpp
  fit_command.cpp
  track_command.cpp)
target_link_libraries(lungstream-pv PRIVATE
  lungstream::pv lungstream::patient_options lungstream::cli CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json lungstream::warnings)
if(GNUPLOT_EXECUTABLE)
  target_compile_definitions(lungstream-pv PRIVATE LUNGSTREAM_GNUPLOT="${GNUPLOT_EXECUTABLE}")
endif()
