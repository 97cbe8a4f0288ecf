// The lung on the GPU: one interleaved vertex buffer, written through its
// mapping every frame, and the index buffer of the topology. A new topology
// (another mesh, a restarted stream) re-creates both.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "gpu_memory.h"

namespace lungstream::viewer {

using Point = std::array<double, 3>;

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
  // Fiducial markers are octahedra of marker_radius_mm (fiducial_markers.h).
  MeshBuffers(const VulkanContext& context, double marker_radius_mm)
      : context_(&context), marker_radius_mm_(marker_radius_mm) {}
  // Re-creates the buffers when the triangles, the vertex count or the
  // fiducials differ from the last call's; otherwise keeps them. Returns true
  // when it re-created. The markers follow the lung's vertices and triangles.
  // Call only while no submitted frame reads the buffers.
  bool set_topology(std::size_t vertex_count, std::span<const std::uint32_t> indices,
                    std::span<const Point> fiducials_mm = {});
  // The mapped vertices of the lung, vertex_count() of them (not the markers').
  std::span<Vertex> vertices();
  std::size_t vertex_count() const { return vertex_count_; }
  std::uint32_t index_count() const { return std::uint32_t(index_count_); }
  void record_bind(VkCommandBuffer commands) const;

 private:
  const VulkanContext* context_;
  double marker_radius_mm_;
  std::size_t vertex_count_ = 0, lung_index_count_ = 0, index_count_ = 0;
  std::vector<Point> fiducials_mm_;
  GpuBuffer vertex_buffer_;
  GpuBuffer index_buffer_;
};

}  // namespace lungstream::viewer
