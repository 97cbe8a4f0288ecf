# lungstream::deform: the displacement field (force sharing, regional
# compliance), the volume polynomial, the Deformer contract and the CPU
# reference deformer. A deformer's integers are on the codec's grid
# (codec::Grid, codec::quantize), so deform depends on the pure codec.
add_library(lungstream_deform
  src/parameters.cpp
  src/field.cpp
  src/volume.cpp
  src/thread_pool.cpp
  src/deform_span.cpp
  src/fused_kernel.cpp
  src/fused_kernel_avx512.cpp
  src/cpu_kernel_choice.cpp
  src/cpu_deformer.cpp)
add_library(lungstream::deform ALIAS lungstream_deform)
target_include_directories(lungstream_deform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_deform
  PUBLIC lungstream::mesh lungstream::codec lungstream::core
  PRIVATE Threads::Threads lungstream::warnings)
