# lungstream::codec: quantization grid, topology, deformation basis, keyframe
# and predicted-frame coding, and a stream's frames in order, all on caller
# buffers and plain structs. No protobuf: proto/ maps them to the messages.
add_library(lungstream_codec
  src/grid.cpp
  src/checksum.cpp
  src/cpu_paths.cpp
  src/section.cpp
  src/positions.cpp
  src/residual.cpp
  src/prediction.cpp
  src/topology.cpp
  src/basis.cpp
  src/frame.cpp
  src/stream.cpp)
add_library(lungstream::codec ALIAS lungstream_codec)
target_include_directories(lungstream_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_codec
  PUBLIC lungstream::core
  PRIVATE meshoptimizer::meshoptimizer zstd::libzstd_shared lungstream::warnings)
# The per-value loops of every frame (quantization, prediction, residuals) vectorize at -O3;
# integer arithmetic keeps them bit-exact whatever the compiler does.
set_source_files_properties(src/prediction.cpp src/residual.cpp PROPERTIES COMPILE_OPTIONS -O3)
set_source_files_properties(src/grid.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
set_target_properties(lungstream_codec PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into liblungstream_sdk.so
