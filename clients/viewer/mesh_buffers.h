// The lung on the GPU, in three vertex buffers the pipeline binds apart:
// positions (binding 0) and normals (binding 1), 3 floats a vertex, written
// straight through their mappings each frame (Client::sample()'s target, the
// local deformer's output); and the static buffer (binding 2), a RestVertex
// a vertex, written once per topology and again when the rest shape changes,
// from which the vertex shader measures each vertex's displacement. The
// fiducial markers' vertices follow the lung's in all three, their triangles
// the lung's in the index buffer. A new topology (another mesh, a restarted
// stream) re-creates them all.
//
// One frame is in flight at a time: the Renderer waits for each frame's
// fence before it returns, so a frame's sample writes while no submitted
// frame reads these buffers, and one copy of each suffices.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "gpu_memory.h"

namespace lungstream::viewer {

using Point = std::array<double, 3>;

struct RestVertex {
  float position[3];  // mm, the vertex at rest (model space)
  float marker;       // 1 for a fiducial marker's vertex, 0 for the lung's
};

class MeshBuffers {
 public:
  // Fiducial markers are octahedra of marker_radius_mm (fiducial_markers.h).
  MeshBuffers(const VulkanContext& context, double marker_radius_mm)
      : context_(&context), marker_radius_mm_(marker_radius_mm) {}
  // Re-creates the buffers when the triangles, the vertex count or the
  // fiducials differ from the last call's; otherwise keeps them. Returns true
  // when it re-created: the markers are written then, the lung's vertices
  // are zero until written (and their rest until set_rest). Call only while
  // no submitted frame reads the buffers.
  bool set_topology(std::size_t vertex_count, std::span<const std::uint32_t> indices,
                    std::span<const Point> fiducials_mm = {});
  // The lung's part of the mapped buffers, 3 * vertex_count() floats each
  // (the markers' vertices follow it).
  std::span<float> positions();
  std::span<float> normals();
  // Writes the lung's rest shape (3 * vertex_count() floats, model space)
  // into the static buffer: one pass over every vertex.
  void set_rest(std::span<const float> rest_positions);
  std::size_t vertex_count() const { return vertex_count_; }
  std::uint32_t index_count() const { return std::uint32_t(index_count_); }
  void record_bind(VkCommandBuffer commands) const;

 private:
  const VulkanContext* context_;
  double marker_radius_mm_;
  std::size_t vertex_count_ = 0, lung_index_count_ = 0, index_count_ = 0;
  std::vector<Point> fiducials_mm_;
  GpuBuffer positions_;
  GpuBuffer normals_;
  GpuBuffer rest_;
  GpuBuffer index_buffer_;
};

}  // namespace lungstream::viewer
