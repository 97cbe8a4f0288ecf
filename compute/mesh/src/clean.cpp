// The cleaning pipeline every loaded mesh goes through (mesh.h, clean_triangles).
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "half_edges.h"
#include "lungstream/mesh/mesh.h"

namespace lungstream::mesh {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

Error bad(std::string_view name, const std::string& what) {
  return parse_error(std::string(name) + ": " + what);
}

// Merges bitwise-equal positions (after -0 -> +0) and drops unreferenced
// vertices. Returns how many referenced vertices were merged into another.
std::size_t weld(std::vector<float>& positions, std::vector<std::uint32_t>& indices) {
  for (float& x : positions) x += 0.0f;  // -0 + 0 = +0, so both zeros weld
  const std::size_t vertex_count = positions.size() / 3;
  std::vector<unsigned int> remap(vertex_count);
  const std::size_t unique = meshopt_generateVertexRemap(remap.data(), indices.data(), indices.size(),
                                                         positions.data(), vertex_count, 3 * sizeof(float));
  std::size_t referenced = 0;
  for (unsigned int r : remap) referenced += r != ~0u;
  std::vector<float> welded(3 * unique);
  meshopt_remapVertexBuffer(welded.data(), positions.data(), vertex_count, 3 * sizeof(float),
                            remap.data());
  meshopt_remapIndexBuffer(indices.data(), indices.data(), indices.size(), remap.data());
  positions = std::move(welded);
  return referenced - unique;
}

// Removes triangles with a repeated vertex, then triangles over the same
// vertex set as an earlier one (either winding). Returns both counts.
std::pair<std::size_t, std::size_t> remove_bad_triangles(std::vector<std::uint32_t>& indices) {
  const std::size_t triangles = indices.size() / 3;
  std::size_t degenerate = 0;
  struct Key {
    std::array<std::uint32_t, 3> sorted;
    std::uint32_t triangle;
  };
  std::vector<Key> keys;
  keys.reserve(triangles);
  for (std::uint32_t t = 0; t < triangles; ++t) {
    std::array<std::uint32_t, 3> v{indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
      ++degenerate;
      continue;
    }
    std::sort(v.begin(), v.end());
    keys.push_back({v, t});
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    return a.sorted != b.sorted ? a.sorted < b.sorted : a.triangle < b.triangle;
  });
  std::vector<bool> keep(triangles, false);
  std::size_t duplicate = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i > 0 && keys[i].sorted == keys[i - 1].sorted)
      ++duplicate;
    else
      keep[keys[i].triangle] = true;
  }
  std::size_t out = 0;
  for (std::size_t t = 0; t < triangles; ++t)
    if (keep[t])
      for (std::size_t k = 0; k < 3; ++k) indices[out++] = indices[3 * t + k];
  indices.resize(out);
  return {degenerate, duplicate};
}

void flip(std::vector<std::uint32_t>& indices, std::size_t triangle) {
  std::swap(indices[3 * triangle + 1], indices[3 * triangle + 2]);
}

struct Orientation {
  std::size_t reoriented = 0, components_flipped = 0, conflicts = 0;
};

// Walks every edge-connected piece from its first triangle, flipping
// neighbours that cross a shared edge the same way; then turns closed pieces
// with negative volume inside out.
Orientation orient(Mesh& mesh) {
  Orientation result;
  const std::size_t triangles = mesh.triangle_count();
  const std::vector<HalfEdge> edges = sorted_half_edges(mesh);
  std::vector<std::uint32_t> partner(mesh.indices.size(), kNone);  // corner across a manifold edge
  std::vector<bool> same_way(mesh.indices.size(), false);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 2) {
      partner[edges[i].corner] = edges[i + 1].corner;
      partner[edges[i + 1].corner] = edges[i].corner;
      same_way[edges[i].corner] = same_way[edges[i + 1].corner] =
          edges[i].forward == edges[i + 1].forward;
    }
    i = j;
  }

  std::vector<std::uint32_t> piece(triangles, kNone);
  std::vector<bool> flipped(triangles, false);
  std::vector<bool> piece_closed;
  std::vector<std::uint32_t> queue;
  for (std::uint32_t seed = 0; seed < triangles; ++seed) {
    if (piece[seed] != kNone) continue;
    const auto id = std::uint32_t(piece_closed.size());
    piece_closed.push_back(true);
    piece[seed] = id;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const std::uint32_t t = queue.back();
      queue.pop_back();
      for (std::uint32_t c = 3 * t; c < 3 * t + 3; ++c) {
        const std::uint32_t other = partner[c];
        if (other == kNone) {
          piece_closed[id] = false;
          continue;
        }
        const std::uint32_t n = other / 3;
        // Crossing the edge the same way is consistent only if exactly one
        // of the two triangles is flipped.
        const bool want = flipped[t] != same_way[c];
        if (piece[n] == kNone) {
          piece[n] = id;
          flipped[n] = want;
          queue.push_back(n);
        } else if (flipped[n] != want) {
          ++result.conflicts;
        }
      }
    }
  }
  for (std::size_t t = 0; t < triangles; ++t)
    if (flipped[t]) flip(mesh.indices, t);
  // An open piece has no inside: keep the winding most of its triangles had.
  std::vector<std::size_t> piece_size(piece_closed.size(), 0), piece_flipped(piece_closed.size(), 0);
  for (std::size_t t = 0; t < triangles; ++t) {
    ++piece_size[piece[t]];
    piece_flipped[piece[t]] += flipped[t];
  }

  // Volume per closed piece, centred on the mesh's bounds to keep the sum exact.
  const Bounds b = bounds(mesh.positions);
  const double cx = (b.min[0] + b.max[0]) / 2, cy = (b.min[1] + b.max[1]) / 2,
               cz = (b.min[2] + b.max[2]) / 2;
  std::vector<double> volume(piece_closed.size(), 0.0);
  for (std::size_t t = 0; t < triangles; ++t) {
    const float* p[3];
    for (std::size_t k = 0; k < 3; ++k) p[k] = &mesh.positions[3 * std::size_t(mesh.indices[3 * t + k])];
    const double ax = double(p[0][0]) - cx, ay = double(p[0][1]) - cy, az = double(p[0][2]) - cz;
    const double bx = double(p[1][0]) - cx, by = double(p[1][1]) - cy, bz = double(p[1][2]) - cz;
    const double qx = double(p[2][0]) - cx, qy = double(p[2][1]) - cy, qz = double(p[2][2]) - cz;
    volume[piece[t]] += ax * (by * qz - bz * qy) + ay * (bz * qx - bx * qz) + az * (bx * qy - by * qx);
  }
  std::vector<bool> inside_out(piece_closed.size(), false);
  for (std::size_t p = 0; p < piece_closed.size(); ++p) {
    if (piece_closed[p] && volume[p] < 0) inside_out[p] = true;
    if (!piece_closed[p] && 2 * piece_flipped[p] > piece_size[p]) inside_out[p] = true;
  }
  for (std::size_t t = 0; t < triangles; ++t)
    if (inside_out[piece[t]]) flip(mesh.indices, t);
  // Count against each piece's original majority winding: the minority is
  // what disagreed with its neighbours; a flipped majority is an inside-out piece.
  std::vector<std::size_t> changed(piece_closed.size(), 0);
  for (std::size_t t = 0; t < triangles; ++t) changed[piece[t]] += flipped[t] != inside_out[piece[t]];
  result.reoriented = 0;
  result.components_flipped = 0;
  for (std::size_t p = 0; p < piece_closed.size(); ++p) {
    if (2 * changed[p] > piece_size[p]) {
      ++result.components_flipped;
      result.reoriented += piece_size[p] - changed[p];
    } else {
      result.reoriented += changed[p];
    }
  }
  return result;
}

}  // namespace

Result<LoadedMesh> clean_triangles(std::vector<float> positions, std::vector<std::uint32_t> indices,
                                   const LoadOptions& options, std::string_view name) {
  LoadedMesh loaded;
  loaded.source = std::string(name);
  LoadReport& report = loaded.report;
  if (positions.size() % 3 != 0 || indices.size() % 3 != 0)
    return bad(name, "coordinate or index count is not a multiple of 3");
  const std::size_t vertex_count = positions.size() / 3;
  report.input_vertices = vertex_count;
  report.input_triangles = indices.size() / 3;
  if (vertex_count > options.max_vertices)
    return bad(name, std::to_string(vertex_count) + " vertices, more than the limit of " +
                         std::to_string(options.max_vertices));
  if (report.input_triangles > options.max_triangles)
    return bad(name, std::to_string(report.input_triangles) + " triangles, more than the limit of " +
                         std::to_string(options.max_triangles));
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= vertex_count)
      return bad(name, "triangle " + std::to_string(i / 3) + " refers to vertex " +
                           std::to_string(indices[i]) + " but there are only " +
                           std::to_string(vertex_count) + " vertices");
  for (std::uint32_t v : indices)
    for (std::size_t k = 0; k < 3; ++k)
      if (!std::isfinite(positions[3 * std::size_t(v) + k]))
        return bad(name, "vertex " + std::to_string(v) + " has a non-finite coordinate");

  if (!indices.empty()) report.welded_vertices = weld(positions, indices);
  else positions.clear();
  std::tie(report.degenerate_removed, report.duplicate_removed) = remove_bad_triangles(indices);
  if (indices.empty()) return bad(name, "no usable triangles");
  // Removing triangles can leave vertices unreferenced: weld again to drop them.
  weld(positions, indices);

  const Bounds b = bounds(positions);
  const auto extent = b.extent();
  report.largest_extent = std::max({extent[0], extent[1], extent[2]});
  if (options.units == Units::automatic) {
    report.units = guess_units(report.largest_extent);
    report.units_guessed = true;
  } else {
    report.units = options.units;
  }
  const double scale = millimetres_per_unit(report.units);
  if (scale != 1.0)
    for (float& x : positions) x = float(double(x) * scale);

  loaded.mesh.positions = std::move(positions);
  loaded.mesh.indices = std::move(indices);
  const Orientation orientation = orient(loaded.mesh);
  if (orientation.conflicts > 0)
    return bad(name, "the surface cannot be oriented consistently (" +
                         std::to_string(orientation.conflicts) + " conflicting edges)");
  report.triangles_reoriented = orientation.reoriented;
  report.components_flipped = orientation.components_flipped;
  report.topology = analyze(loaded.mesh);
  if (options.require_closed) {
    const Topology& t = report.topology;
    if (t.boundary_edges > 0)
      return bad(name, "open surface: " + std::to_string(t.boundary_edges) +
                           " boundary edges (volume needs a closed mesh)");
    if (t.nonmanifold_edges > 0)
      return bad(name, "non-manifold surface: " + std::to_string(t.nonmanifold_edges) +
                           " edges shared by more than two triangles");
    if (volume_ml(loaded.mesh) <= 0.0) return bad(name, "the surface encloses no volume");
  }
  return loaded;
}

}  // namespace lungstream::mesh
