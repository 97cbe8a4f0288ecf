// A window's swapchain, fed by copying the offscreen target's colour image
// into the acquired image (vkCmdBlitImage converts RGBA to the window's
// format), so the window shows exactly what the offscreen mode renders. The
// presented image can also be read back, for a screenshot of the window.
#pragma once

#include <cstdint>
#include <vector>

#include "command_recorder.h"
#include "gpu_memory.h"
#include "offscreen_target.h"

namespace lungstream::viewer {

class Swapchain {
 public:
  // Throws on a Vulkan failure; `extent` is the window's framebuffer size.
  Swapchain(const VulkanContext& context, VkSurfaceKHR surface, VkExtent2D extent);
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;
  ~Swapchain();

  VkExtent2D extent() const { return extent_; }
  // Copies `source` into the next image and presents it; with `screenshot`
  // also reads the presented pixels back as RGBA rows. Returns false when the
  // window changed size and the swapchain must be re-created.
  bool present(VkImage source, VkExtent2D source_extent, std::vector<std::uint8_t>* screenshot);

 private:
  const VulkanContext& context_;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{};
  std::vector<VkImage> images_;
  VkSemaphore acquired_ = VK_NULL_HANDLE, copied_ = VK_NULL_HANDLE;
  CommandRecorder commands_;
  GpuBuffer readback_;
};

}  // namespace lungstream::viewer
