# lungstream::patient_options: the patient flags (--preset, --frc, ...) that
# lungstream-pv, lungstream-mesh and lungstream-server share, on CLI11.
add_library(lungstream_patient_options STATIC src/patient_options.cpp)
add_library(lungstream::patient_options ALIAS lungstream_patient_options)
target_include_directories(lungstream_patient_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_patient_options
  PUBLIC lungstream::pv CLI11::CLI11
  PRIVATE lungstream::warnings)
