// The glTF node hierarchy, checked without recursion.
#include "gltf_node_tree.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace lungstream::mesh {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::size_t kNoParent = ~std::size_t{0};

// A member that must be an index into a list of `size` entries.
Result<std::size_t> index_member(const fs::path& path, const json& value, std::size_t size,
                                 const std::string& where) {
  if (!value.is_number_unsigned() || value.get<std::uint64_t>() >= size)
    return parse_error(path.string() + ": glTF " + where + " is not an index below " +
                       std::to_string(size));
  return std::size_t(value.get<std::uint64_t>());
}

Result<std::vector<std::size_t>> parents_of(const fs::path& path, const json& nodes,
                                            std::size_t meshes) {
  std::vector<std::size_t> parent(nodes.size(), kNoParent);
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const std::string where = "nodes[" + std::to_string(n) + "]";
    if (!nodes[n].is_object())
      return parse_error(path.string() + ": glTF " + where + " is not an object");
    if (nodes[n].contains("mesh"))
      if (auto mesh = index_member(path, nodes[n]["mesh"], meshes, where + ".mesh"); !mesh)
        return mesh.error();
    if (!nodes[n].contains("children")) continue;
    const json& children = nodes[n]["children"];
    if (!children.is_array())
      return parse_error(path.string() + ": glTF " + where + ".children is not a list");
    for (const json& entry : children) {
      auto child = index_member(path, entry, nodes.size(), where + ".children");
      if (!child) return child.error();
      if (parent[*child] != kNoParent)
        return parse_error(path.string() + ": glTF node " + std::to_string(*child) +
                           (parent[*child] == n
                                ? " is listed twice as a child of node " + std::to_string(n)
                                : " has two parents (nodes " + std::to_string(parent[*child]) +
                                      " and " + std::to_string(n) + ")") +
                           "; glTF nodes must form trees");
      parent[*child] = n;
    }
  }
  return parent;
}

}  // namespace

Status check_gltf_node_tree(const fs::path& path, const json& nodes, const json& scenes,
                            std::size_t meshes, const LoadOptions& options) {
  auto parents = parents_of(path, nodes, meshes);
  if (!parents) return parents.error();
  const std::vector<std::size_t>& parent = *parents;

  // Depth first from every root, on an explicit stack of (node, level).
  std::size_t reached = 0;
  std::vector<std::pair<std::size_t, std::size_t>> stack;
  for (std::size_t root = 0; root < nodes.size(); ++root) {
    if (parent[root] != kNoParent) continue;
    stack.emplace_back(root, 1);
    while (!stack.empty()) {
      const auto [node, level] = stack.back();
      stack.pop_back();
      ++reached;
      if (level > options.max_node_depth)
        return parse_error(
            path.string() + ": the glTF node hierarchy is deeper than the limit of " +
            std::to_string(options.max_node_depth) + " levels (node " + std::to_string(node) + ")");
      if (nodes[node].contains("children"))
        for (const json& child : nodes[node]["children"])
          stack.emplace_back(std::size_t(child.get<std::uint64_t>()), level + 1);
    }
  }
  // Every node has at most one parent, so a node no root reaches hangs on a cycle.
  if (reached != nodes.size())
    return parse_error(path.string() + ": glTF nodes form a cycle: " +
                       std::to_string(nodes.size() - reached) + " of them hang from no root");

  std::vector<std::size_t> listed_in(nodes.size(), kNoParent);  // the scene that last listed a node
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const std::string where = "scenes[" + std::to_string(s) + "].nodes";
    if (!scenes[s].is_object() || !scenes[s].contains("nodes")) continue;
    if (!scenes[s]["nodes"].is_array())
      return parse_error(path.string() + ": glTF " + where + " is not a list");
    for (const json& entry : scenes[s]["nodes"]) {
      auto node = index_member(path, entry, nodes.size(), where);
      if (!node) return node.error();
      if (parent[*node] != kNoParent || listed_in[*node] == s)
        return parse_error(path.string() + ": glTF " + where + " lists node " +
                           std::to_string(*node) +
                           (listed_in[*node] == s ? " twice" : ", which has a parent") +
                           "; a scene's nodes must be distinct roots");
      listed_in[*node] = s;
    }
  }
  return Ok{};
}

}  // namespace lungstream::mesh
