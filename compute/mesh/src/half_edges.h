// Triangle edges sorted by their undirected key: the shared first step of
// topology analysis and orientation.
#pragma once

#include <cstdint>
#include <vector>

#include "lungstream/mesh/mesh.h"

namespace lungstream::mesh {

struct HalfEdge {
  std::uint64_t key;     // min << 32 | max of the two vertices
  std::uint32_t corner;  // 3 * triangle + k: the edge from corner k to corner k+1
  bool forward;          // runs from the smaller vertex to the larger
};

// One entry per triangle corner, sorted by key then corner.
std::vector<HalfEdge> sorted_half_edges(const Mesh& mesh);

}  // namespace lungstream::mesh
