#include "mesh_buffers.h"

#include <algorithm>

#include "fiducial_markers.h"

namespace lungstream::viewer {
namespace {

GpuBuffer vertex_buffer(const VulkanContext& context, std::size_t vertices, std::size_t bytes_a_vertex) {
  return GpuBuffer(context, std::max<std::size_t>(vertices, 1) * bytes_a_vertex, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
}

}  // namespace

bool MeshBuffers::set_topology(std::size_t vertex_count, std::span<const std::uint32_t> indices,
                               std::span<const Point> fiducials_mm) {
  const auto* kept = static_cast<const std::uint32_t*>(index_buffer_.mapped());
  const bool same = vertex_count == vertex_count_ && indices.size() == lung_index_count_ &&
                    std::equal(indices.begin(), indices.end(), kept) &&
                    std::equal(fiducials_mm.begin(), fiducials_mm.end(), fiducials_mm_.begin(), fiducials_mm_.end());
  if (same) return false;
  const MarkerGeometry markers = fiducial_markers(fiducials_mm, marker_radius_mm_, std::uint32_t(vertex_count));
  const std::size_t marker_vertices = markers.positions.size() / 3, vertices = vertex_count + marker_vertices;
  const std::size_t all = indices.size() + markers.indices.size();
  positions_ = vertex_buffer(*context_, vertices, 3 * sizeof(float));
  normals_ = vertex_buffer(*context_, vertices, 3 * sizeof(float));
  rest_ = vertex_buffer(*context_, vertices, sizeof(RestVertex));
  index_buffer_ =
      GpuBuffer(*context_, std::max<std::size_t>(all, 1) * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  auto* index_out = static_cast<std::uint32_t*>(index_buffer_.mapped());
  std::copy(indices.begin(), indices.end(), index_out);
  std::copy(markers.indices.begin(), markers.indices.end(), index_out + indices.size());
  auto* position_out = static_cast<float*>(positions_.mapped());
  auto* normal_out = static_cast<float*>(normals_.mapped());
  auto* rest_out = static_cast<RestVertex*>(rest_.mapped());
  std::fill(position_out, position_out + 3 * vertex_count, 0.0f);
  std::fill(normal_out, normal_out + 3 * vertex_count, 0.0f);
  std::fill(rest_out, rest_out + vertex_count, RestVertex{{0, 0, 0}, 0});
  std::copy(markers.positions.begin(), markers.positions.end(), position_out + 3 * vertex_count);
  std::copy(markers.normals.begin(), markers.normals.end(), normal_out + 3 * vertex_count);
  for (std::size_t v = 0; v < marker_vertices; ++v) {
    const float* p = &markers.positions[3 * v];
    rest_out[vertex_count + v] = {{p[0], p[1], p[2]}, 1};
  }
  vertex_count_ = vertex_count;
  lung_index_count_ = indices.size();
  index_count_ = all;
  fiducials_mm_.assign(fiducials_mm.begin(), fiducials_mm.end());
  return true;
}

std::span<float> MeshBuffers::positions() { return {static_cast<float*>(positions_.mapped()), 3 * vertex_count_}; }

std::span<float> MeshBuffers::normals() { return {static_cast<float*>(normals_.mapped()), 3 * vertex_count_}; }

void MeshBuffers::set_rest(std::span<const float> rest_positions) {
  auto* out = static_cast<RestVertex*>(rest_.mapped());
  for (std::size_t v = 0; v < vertex_count_; ++v)
    out[v] = {{rest_positions[3 * v], rest_positions[3 * v + 1], rest_positions[3 * v + 2]}, 0};
}

void MeshBuffers::record_bind(VkCommandBuffer commands) const {
  const std::array<VkBuffer, 3> buffers{positions_.get(), normals_.get(), rest_.get()};
  const std::array<VkDeviceSize, 3> offsets{0, 0, 0};
  vkCmdBindVertexBuffers(commands, 0, std::uint32_t(buffers.size()), buffers.data(), offsets.data());
  vkCmdBindIndexBuffer(commands, index_buffer_.get(), 0, VK_INDEX_TYPE_UINT32);
}

}  // namespace lungstream::viewer
