# lungstream::mesh: the surface mesh type, loading (content sniffing, limits
# checked before assimp, assimp behind a guarded file system), welding
# (meshoptimizer), validation, the built-in lung, writing.
add_library(lungstream_mesh
  src/geometry.cpp
  src/clean.cpp
  src/load.cpp
  src/content_format.cpp
  src/ply_limits.cpp
  src/stl_limits.cpp
  src/obj_limits.cpp
  src/text_statements.cpp
  src/gltf_file_limits.cpp
  src/gltf_json_limits.cpp
  src/gltf_node_tree.cpp
  src/referenced_files.cpp
  src/guarded_io_system.cpp
  src/builtin_lung.cpp
  src/landmarks.cpp
  src/write.cpp)
add_library(lungstream::mesh ALIAS lungstream_mesh)
target_include_directories(lungstream_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lungstream_mesh
  PUBLIC lungstream::core
  PRIVATE assimp::assimp meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json lungstream::warnings)

add_subdirectory(app)
