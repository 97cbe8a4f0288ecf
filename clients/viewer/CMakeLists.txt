# lungstream-view: the renderer (Vulkan graphics on the shaders' embedded
# SPIR-V, libpng for the images, GLFW for --window, the OpenXR loader for
# --xr); a live stream comes through the client SDK (lungstream::sdk). The local lung
# uses the mesh, the deformation model and the PV driver.
find_package(PNG REQUIRED)
find_package(OpenXR REQUIRED)
find_package(glfw3 3.3 REQUIRED)
add_executable(lungstream-view
  main.cpp
  view_options.cpp
  camera.cpp
  colour_mode.cpp
  frame_stats.cpp
  local_lung.cpp
  vulkan_context.cpp
  vulkan_errors.cpp
  gpu_memory.cpp
  offscreen_target.cpp
  mesh_pipeline.cpp
  mesh_buffers.cpp
  fiducial_markers.cpp
  registration_view.cpp
  command_recorder.cpp
  renderer.cpp
  png_writer.cpp
  stream_lung.cpp
  frame_view.cpp
  offscreen_mode.cpp
  swapchain.cpp
  window_mode.cpp
  xr_runtime.cpp
  xr_mode.cpp
  image_copy.cpp
  # the transform JSON lungstream-register writes, read as it reads it
  ${PROJECT_SOURCE_DIR}/clients/register/transform_file.cpp)
target_include_directories(lungstream-view PRIVATE ${PROJECT_SOURCE_DIR}/clients/register)
target_link_libraries(lungstream-view PRIVATE
  lungstream::sdk lungstream::mesh lungstream::deform lungstream::pv lungstream::patient_options lungstream::cli lungstream::shaders
  Vulkan::Vulkan PNG::PNG OpenXR::openxr_loader glfw CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  lungstream::warnings)
