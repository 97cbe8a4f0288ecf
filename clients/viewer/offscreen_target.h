// An offscreen image to draw one eye into: RGBA8 colour and 32-bit depth, the
// render pass that clears them (black, far), and host buffers the rendered
// pixels are copied back into. The mask is read from depth: a pixel the lung
// covers has depth below the cleared 1.0.
#pragma once

#include <cstdint>
#include <span>

#include "gpu_memory.h"

namespace lungstream::viewer {

constexpr VkFormat kColourFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

// The render pass every viewer pipeline is built for: colour and depth
// cleared, both stored and left ready to copy out. Throws on a Vulkan failure.
class RenderPass {
 public:
  explicit RenderPass(const VulkanContext& context);
  RenderPass(const RenderPass&) = delete;
  RenderPass& operator=(const RenderPass&) = delete;
  ~RenderPass();
  VkRenderPass get() const { return pass_; }

 private:
  VkDevice device_;
  VkRenderPass pass_ = VK_NULL_HANDLE;
};

class OffscreenTarget {
 public:
  OffscreenTarget(const VulkanContext& context, const RenderPass& pass, VkExtent2D extent);
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  ~OffscreenTarget();

  VkExtent2D extent() const { return extent_; }
  VkFramebuffer framebuffer() const { return framebuffer_; }
  // The colour image, in TRANSFER_SRC_OPTIMAL after a frame (a window copies from it).
  VkImage colour_image() const { return colour_.get(); }
  // Records the copies of colour and depth into the host buffers; the render
  // pass left both images in TRANSFER_SRC_OPTIMAL.
  void record_readback(VkCommandBuffer commands) const;
  // Valid after the readback's submission has completed.
  std::span<const std::uint8_t> rgba() const;
  std::span<const float> depth() const;

 private:
  VkDevice device_;
  VkExtent2D extent_;
  GpuImage colour_;
  GpuImage depth_;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
  GpuBuffer colour_readback_;
  GpuBuffer depth_readback_;
};

}  // namespace lungstream::viewer
