// The checks load_file runs on a file before assimp reads it, one per format:
// every count the file claims is held against the bytes that carry it and
// against LoadOptions, so that nothing is allocated for a claim the file
// cannot back. Each returns Ok or one parse error naming `path` and the limit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "lungstream/mesh/mesh.h"
#include "lungstream/result.h"

namespace lungstream::mesh {

// `size` is the file's size in bytes, checked against max_file_bytes already.
Status check_ply_limits(const std::filesystem::path& path, std::uintmax_t size,
                        const LoadOptions& options);
Status check_binary_stl_limits(const std::filesystem::path& path, std::uintmax_t size,
                               const LoadOptions& options);
Status check_ascii_stl_limits(const std::filesystem::path& path, const LoadOptions& options);
Status check_obj_limits(const std::filesystem::path& path, const LoadOptions& options);
Status check_glb_limits(const std::filesystem::path& path, std::uintmax_t size,
                        const LoadOptions& options);
Status check_gltf_limits(const std::filesystem::path& path, std::uintmax_t size,
                         const LoadOptions& options);

// The JSON of a glTF 2.0 asset (a .gltf file, or a GLB's JSON chunk; then
// `binary_chunk_bytes` is the length of its BIN chunk, which a buffer without
// a uri refers to). Nesting, node hierarchy, list lengths, the extents of
// buffers, views and accessors, the vertex and triangle totals, and every
// external uri (inside the folder of `path` unless allowed).
Status check_gltf_json(const std::filesystem::path& path, std::string_view json,
                       const std::uint64_t* binary_chunk_bytes, const LoadOptions& options);

// Ok when `count` <= `limit`; else "PATH: CLAIM COUNT NOUN, more than the
// limit of LIMIT" (e.g. "the STL holds", "triangles").
inline Status within_limit(const std::filesystem::path& path, const std::string& claim,
                           std::uintmax_t count, const std::string& noun, std::uintmax_t limit) {
  if (count <= limit) return Ok{};
  return parse_error(path.string() + ": " + claim + " " + std::to_string(count) + " " + noun +
                     ", more than the limit of " + std::to_string(limit));
}

// Limits a file's own structure sets whatever the options say.
constexpr std::size_t kMaxJsonDepth = 64;  // glTF's schema needs about 8 levels
// 2^24 JSON values at the default max_scene_objects; a lung asset has a few hundred.
constexpr std::uint64_t kJsonValuesPerSceneObject = 16;
constexpr std::size_t kMaxPlyHeaderBytes = 65536;

}  // namespace lungstream::mesh
