// glTF nodes must form trees (glTF 2.0, 3.5.3): assimp walks them by
// recursion, so a deep chain overflows its stack, a cycle never ends, and a
// node with two parents (or a scene listing a root twice) is copied once per
// path, which doubles the mesh with every level.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "lungstream/mesh/mesh.h"
#include "lungstream/result.h"

namespace lungstream::mesh {

// `nodes` and `scenes` are the asset's lists (arrays, possibly empty); meshes
// is the length of its mesh list. Walks the hierarchy iteratively. Errors
// (Code::parse, naming `path`): an index out of range, a node with two
// parents, a cycle, a hierarchy deeper than options.max_node_depth, a scene
// that lists a node twice or lists a node that has a parent.
Status check_gltf_node_tree(const std::filesystem::path& path, const nlohmann::json& nodes,
                            const nlohmann::json& scenes, std::size_t meshes,
                            const LoadOptions& options);

}  // namespace lungstream::mesh
