#include "mesh_buffers.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fiducial_markers.h"

namespace lungstream::viewer {

void write_vertices(std::span<const float> positions, std::span<const float> normals, std::span<const float> rest,
                    std::span<Vertex> out) {
  for (std::size_t v = 0; v < out.size(); ++v) {
    double moved = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      out[v].position[i] = positions[3 * v + i];
      out[v].normal[i] = normals[3 * v + i];
      const double d = double(positions[3 * v + i]) - double(rest[3 * v + i]);
      moved += d * d;
    }
    out[v].scalar = float(std::sqrt(moved));
  }
}

bool MeshBuffers::set_topology(std::size_t vertex_count, std::span<const std::uint32_t> indices,
                               std::span<const Point> fiducials_mm) {
  const auto* kept = static_cast<const std::uint32_t*>(index_buffer_.mapped());
  const bool same = vertex_count == vertex_count_ && indices.size() == lung_index_count_ &&
                    std::equal(indices.begin(), indices.end(), kept) &&
                    std::equal(fiducials_mm.begin(), fiducials_mm.end(), fiducials_mm_.begin(), fiducials_mm_.end());
  if (same) return false;
  const MarkerGeometry markers = fiducial_markers(fiducials_mm, marker_radius_mm_, std::uint32_t(vertex_count));
  const std::size_t vertices = vertex_count + markers.vertices.size(), all = indices.size() + markers.indices.size();
  vertex_buffer_ =
      GpuBuffer(*context_, std::max<std::size_t>(vertices, 1) * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  index_buffer_ =
      GpuBuffer(*context_, std::max<std::size_t>(all, 1) * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  auto* index_out = static_cast<std::uint32_t*>(index_buffer_.mapped());
  std::copy(indices.begin(), indices.end(), index_out);
  std::copy(markers.indices.begin(), markers.indices.end(), index_out + indices.size());
  auto* vertex_out = static_cast<Vertex*>(vertex_buffer_.mapped());
  std::copy(markers.vertices.begin(), markers.vertices.end(), vertex_out + vertex_count);
  vertex_count_ = vertex_count;
  lung_index_count_ = indices.size();
  index_count_ = all;
  fiducials_mm_.assign(fiducials_mm.begin(), fiducials_mm.end());
  return true;
}

std::span<Vertex> MeshBuffers::vertices() {
  return {static_cast<Vertex*>(vertex_buffer_.mapped()), vertex_count_};
}

void MeshBuffers::record_bind(VkCommandBuffer commands) const {
  const VkBuffer buffer = vertex_buffer_.get();
  const VkDeviceSize offset = 0;
  vkCmdBindVertexBuffers(commands, 0, 1, &buffer, &offset);
  vkCmdBindIndexBuffer(commands, index_buffer_.get(), 0, VK_INDEX_TYPE_UINT32);
}

}  // namespace lungstream::viewer
