# lungstream::vulkan: the Vulkan context and the GPU deformer. Vulkan is loaded
# at run time (dlopen), so only the headers are a build dependency.
add_library(lungstream_vulkan
  src/vulkan_api.cpp
  src/check.cpp
  src/context.cpp
  src/buffers.cpp
  src/pipeline.cpp
  src/gpu_deformer.cpp
  src/vulkan_deformer.cpp
  src/copy_time.cpp)
add_library(lungstream::vulkan ALIAS lungstream_vulkan)
target_include_directories(lungstream_vulkan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_vulkan
  PUBLIC lungstream::core lungstream::deform
  PRIVATE lungstream::shaders Vulkan::Headers spdlog::spdlog ${CMAKE_DL_LIBS} lungstream::warnings)
