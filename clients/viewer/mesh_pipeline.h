// The graphics pipeline that draws the lung (shaders/mesh_vertex.vert and
// mesh_fragment.frag): triangles wound counter-clockwise seen from outside,
// so back faces are culled; depth tested and written; optionally blended for
// a translucent lung (then depth is tested but not written).
#pragma once

#include <array>

#include "offscreen_target.h"

namespace lungstream::viewer {

// The push constants both shaders read, in the GLSL block's layout.
struct ViewConstants {
  std::array<float, 16> clip_from_world;  // column-major, as GLSL's mat4
  std::array<float, 4> eye_world;         // xyz, mm
  std::array<float, 4> params;            // colour mode, phase, displacement max mm, alpha
};
static_assert(sizeof(ViewConstants) == 96);

class MeshPipeline {
 public:
  // Throws on a Vulkan failure.
  MeshPipeline(const VulkanContext& context, VkRenderPass pass, bool translucent);
  MeshPipeline(const MeshPipeline&) = delete;
  MeshPipeline& operator=(const MeshPipeline&) = delete;
  ~MeshPipeline();

  VkPipeline get() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }

 private:
  VkDevice device_;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace lungstream::viewer
