#include "mesh_buffers.h"

#include <algorithm>
#include <cmath>
#include <cstring>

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

bool MeshBuffers::set_topology(std::size_t vertex_count, std::span<const std::uint32_t> indices) {
  const bool same = vertex_count == vertex_count_ && indices.size() == index_count_ &&
                    std::equal(indices.begin(), indices.end(), static_cast<const std::uint32_t*>(index_buffer_.mapped()));
  if (same) return false;
  vertex_buffer_ = GpuBuffer(*context_, std::max<std::size_t>(vertex_count, 1) * sizeof(Vertex),
                             VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  index_buffer_ = GpuBuffer(*context_, std::max<std::size_t>(indices.size(), 1) * sizeof(std::uint32_t),
                            VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  if (!indices.empty()) std::memcpy(index_buffer_.mapped(), indices.data(), indices.size_bytes());
  vertex_count_ = vertex_count;
  index_count_ = indices.size();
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
