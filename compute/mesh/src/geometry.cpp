// Units, bounds, volume, topology and the vertex graph.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "lungstream/mesh/mesh.h"
#include "half_edges.h"
#include "union_find.h"

namespace lungstream::mesh {

std::string_view units_name(Units units) {
  switch (units) {
    case Units::mm: return "mm";
    case Units::cm: return "cm";
    case Units::m: return "m";
    case Units::automatic: return "auto";
  }
  return "?";
}

Result<Units> parse_units(std::string_view text) {
  for (Units u : {Units::mm, Units::cm, Units::m, Units::automatic})
    if (text == units_name(u)) return u;
  return invalid_argument("units must be mm, cm, m or auto, got '" + std::string(text) + "'");
}

double millimetres_per_unit(Units units) {
  switch (units) {
    case Units::mm: return 1.0;
    case Units::cm: return 10.0;
    case Units::m: return 1000.0;
    case Units::automatic: break;
  }
  throw std::logic_error("millimetres_per_unit: units must be decided first");
}

Units guess_units(double extent) {
  // Thresholds sit between the plausible ranges of a lung pair (largest
  // extent 150-350 mm): 40 mm is too small for lungs in mm, 40 cm is
  // plausible; 1.5 m is implausible in cm's neighbour unit, 1.5 cm in m is not.
  if (extent >= 40.0) return Units::mm;
  if (extent >= 1.5) return Units::cm;
  return Units::m;
}

Bounds bounds(std::span<const float> positions) {
  Bounds b;
  if (positions.size() < 3) return b;
  for (int k = 0; k < 3; ++k) {
    b.min[std::size_t(k)] = std::numeric_limits<double>::infinity();
    b.max[std::size_t(k)] = -std::numeric_limits<double>::infinity();
  }
  for (std::size_t i = 0; i + 2 < positions.size(); i += 3)
    for (std::size_t k = 0; k < 3; ++k) {
      b.min[k] = std::min(b.min[k], double(positions[i + k]));
      b.max[k] = std::max(b.max[k], double(positions[i + k]));
    }
  return b;
}

double signed_volume_mm3(std::span<const float> positions, std::span<const std::uint32_t> indices) {
  // Sum of signed tetrahedra against the origin. Centring on the first vertex
  // keeps the products small, so the double sum loses nothing that matters.
  if (indices.size() < 3) return 0.0;
  const double ox = positions[0], oy = positions[1], oz = positions[2];
  double sum = 0.0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const float* a = &positions[3 * std::size_t(indices[t])];
    const float* b = &positions[3 * std::size_t(indices[t + 1])];
    const float* c = &positions[3 * std::size_t(indices[t + 2])];
    const double ax = double(a[0]) - ox, ay = double(a[1]) - oy, az = double(a[2]) - oz;
    const double bx = double(b[0]) - ox, by = double(b[1]) - oy, bz = double(b[2]) - oz;
    const double cx = double(c[0]) - ox, cy = double(c[1]) - oy, cz = double(c[2]) - oz;
    sum += ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
  }
  return sum / 6.0;
}

Topology analyze(const Mesh& mesh) {
  Topology topology;
  const std::size_t vertices = mesh.vertex_count();
  const std::vector<HalfEdge> edges = sorted_half_edges(mesh);

  UnionFind vertex_sets(vertices);
  // Corner c of triangle t is the vertex indices[c]; corners meeting across a
  // manifold edge belong to the same fan around their vertex.
  UnionFind fans(mesh.indices.size());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const std::size_t count = j - i;
    if (count == 1) ++topology.boundary_edges;
    if (count > 2) ++topology.nonmanifold_edges;
    if (count == 2) {
      if (edges[i].forward == edges[i + 1].forward) ++topology.inconsistent_edges;
      const std::uint32_t c0 = edges[i].corner, c1 = edges[i + 1].corner;
      const std::uint32_t t0 = c0 - c0 % 3, t1 = c1 - c1 % 3;
      // Both ends of the shared edge: find the corner of each triangle there.
      for (std::uint32_t end : {std::uint32_t(edges[i].key >> 32), std::uint32_t(edges[i].key)}) {
        std::uint32_t k0 = t0, k1 = t1;
        while (mesh.indices[k0] != end) ++k0;
        while (mesh.indices[k1] != end) ++k1;
        fans.unite(k0, k1);
      }
    }
    vertex_sets.unite(std::uint32_t(edges[i].key >> 32), std::uint32_t(edges[i].key));
    i = j;
  }

  std::vector<std::uint32_t> fan_of_vertex(vertices, std::numeric_limits<std::uint32_t>::max());
  std::vector<bool> nonmanifold(vertices, false);
  for (std::uint32_t c = 0; c < mesh.indices.size(); ++c) {
    const std::uint32_t v = mesh.indices[c], root = fans.find(c);
    if (fan_of_vertex[v] == std::numeric_limits<std::uint32_t>::max())
      fan_of_vertex[v] = root;
    else if (fan_of_vertex[v] != root)
      nonmanifold[v] = true;
  }
  std::vector<bool> root_seen(vertices, false);
  for (std::uint32_t v = 0; v < vertices; ++v) {
    if (fan_of_vertex[v] == std::numeric_limits<std::uint32_t>::max()) {
      ++topology.unreferenced_vertices;
      continue;
    }
    if (nonmanifold[v]) ++topology.nonmanifold_vertices;
    const std::uint32_t root = vertex_sets.find(v);
    if (!root_seen[root]) {
      root_seen[root] = true;
      ++topology.components;
    }
  }
  return topology;
}

VertexGraph vertex_graph(const Mesh& mesh) {
  const std::size_t vertices = mesh.vertex_count();
  VertexGraph graph;
  // Count with repeats (each triangle names an edge once per side), fill,
  // then sort and deduplicate each short row in place.
  std::vector<std::uint32_t> start(vertices + 1, 0);
  for (std::uint32_t v : mesh.indices) start[v + 1] += 2;
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  std::vector<std::uint32_t> raw(start.back());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3];
      raw[fill[a]++] = b;
      raw[fill[b]++] = a;
    }
  graph.offsets.assign(vertices + 1, 0);
  std::size_t out = 0;
  for (std::size_t v = 0; v < vertices; ++v) {
    auto first = raw.begin() + start[v], last = raw.begin() + start[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    for (auto it = first; it != last; ++it) raw[out++] = *it;
    graph.offsets[v + 1] = std::uint32_t(out);
  }
  raw.resize(out);
  raw.shrink_to_fit();
  graph.neighbours = std::move(raw);
  return graph;
}

std::vector<HalfEdge> sorted_half_edges(const Mesh& mesh) {
  std::vector<HalfEdge> edges(mesh.indices.size());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3];
      const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
      edges[3 * t + k] = {lo << 32 | hi, std::uint32_t(3 * t + k), a < b};
    }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.corner < y.corner;
  });
  return edges;
}

}  // namespace lungstream::mesh
