# lungstream-mesh: info, convert and deform from the command line. The program
# (not the mesh library) also links the deformation model and the PV driver,
# and the deformer factory (lungstream::vulkan) for `deform`, and the patient
# flags the programs share (lungstream::patient_options).
add_executable(lungstream-mesh
  main.cpp
  source_options.cpp
  info_command.cpp
  convert_command.cpp
  deform_command.cpp)
target_link_libraries(lungstream-mesh PRIVATE
  lungstream::mesh lungstream::deform lungstream::vulkan lungstream::pv lungstream::patient_options lungstream::cli
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json lungstream::warnings)
