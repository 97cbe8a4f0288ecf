// Area-weighted unit vertex normals of one stream's topology: each vertex
// sums the cross products of its triangles (their length is twice the
// area), then normalizes. Two passes that need no locks, each split across
// threads for large meshes: face normals per triangle, then a sum per
// vertex over its triangles (a vertex-to-triangle table built once per
// stream).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lungstream::sdk {

class VertexNormals {
 public:
  // Meshes with at least this many vertices are split across threads.
  static constexpr std::size_t kThreadedFrom = 100'000;

  // Triangle indices must be < vertices (the stream's checks ensure it).
  VertexNormals(const std::vector<std::uint32_t>& indices, std::size_t vertices);

  // out: 3 floats a vertex. reversed: triangles wound the other way (a
  // mirrored convention). A vertex of no triangle, or of only degenerate
  // ones, gets (0, 0, 0). scratch holds the face normals (resized here), so
  // calls from several threads at once each bring their own.
  void compute(const float* positions, bool reversed, float* out, std::vector<float>& scratch) const;

  std::size_t vertices() const { return vertex_count_; }

 private:
  void face_normals(const float* positions, bool reversed, std::size_t begin, std::size_t end,
                    float* face_normal) const;
  void vertex_normals(std::size_t begin, std::size_t end, const float* face_normal, float* out) const;

  const std::vector<std::uint32_t>& indices_;
  std::size_t vertex_count_;
  std::vector<std::uint32_t> first_face_;  // CSR: vertex v's faces at [first_face_[v], first_face_[v+1])
  std::vector<std::uint32_t> faces_;
};

}  // namespace lungstream::sdk
