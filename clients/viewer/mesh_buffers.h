// The lung on the GPU: one interleaved vertex buffer, written through its
// mapping every frame, and the index buffer of the topology. A new topology
// (another mesh, a restarted stream) re-creates both.
#pragma once

#include <cstdint>
#include <span>

#include "gpu_memory.h"

namespace lungstream::viewer {

struct Vertex {
  float position[3];  // mm, world
  float normal[3];    // unit
  float scalar;       // displacement from rest, mm; negative marks a fiducial
};

// Interleaves positions and normals (3 floats a vertex each) into `out`, with
// each vertex's distance from `rest` as its scalar; all hold out.size() vertices.
void write_vertices(std::span<const float> positions, std::span<const float> normals, std::span<const float> rest,
                    std::span<Vertex> out);

class MeshBuffers {
 public:
  explicit MeshBuffers(const VulkanContext& context) : context_(&context) {}
  // Re-creates the buffers when the triangles or the vertex count differ from
  // the last call's; otherwise keeps them. Returns true when it re-created.
  // Call only while no submitted frame reads the buffers.
  bool set_topology(std::size_t vertex_count, std::span<const std::uint32_t> indices);
  // The mapped vertices, vertex_count() of them.
  std::span<Vertex> vertices();
  std::size_t vertex_count() const { return vertex_count_; }
  std::uint32_t index_count() const { return std::uint32_t(index_count_); }
  void record_bind(VkCommandBuffer commands) const;

 private:
  const VulkanContext* context_;
  std::size_t vertex_count_ = 0, index_count_ = 0;
  GpuBuffer vertex_buffer_;
  GpuBuffer index_buffer_;
};

}  // namespace lungstream::viewer
