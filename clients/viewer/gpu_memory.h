// Move-only Vulkan buffers and images with their own device memory. A
// host-visible buffer stays mapped for its whole life, so the vertex buffer is
// written straight from the CPU each frame.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>

#include "vulkan_context.h"

namespace lungstream::viewer {

class GpuBuffer {
 public:
  GpuBuffer() = default;
  // Host-visible and coherent, mapped. Throws on a Vulkan failure.
  GpuBuffer(const VulkanContext& context, VkDeviceSize bytes, VkBufferUsageFlags usage);
  GpuBuffer(GpuBuffer&& other) noexcept { *this = std::move(other); }
  GpuBuffer& operator=(GpuBuffer&& other) noexcept;
  GpuBuffer(const GpuBuffer&) = delete;
  GpuBuffer& operator=(const GpuBuffer&) = delete;
  ~GpuBuffer() { reset(); }

  VkBuffer get() const { return buffer_; }
  void* mapped() const { return mapped_; }
  VkDeviceSize size() const { return size_; }

 private:
  void reset();
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  void* mapped_ = nullptr;
  VkDeviceSize size_ = 0;
};

class GpuImage {
 public:
  GpuImage() = default;
  // A device-local 2D image and its view. Throws on a Vulkan failure.
  GpuImage(const VulkanContext& context, VkFormat format, VkExtent2D extent, VkImageUsageFlags usage,
           VkImageAspectFlags aspect);
  GpuImage(GpuImage&& other) noexcept { *this = std::move(other); }
  GpuImage& operator=(GpuImage&& other) noexcept;
  GpuImage(const GpuImage&) = delete;
  GpuImage& operator=(const GpuImage&) = delete;
  ~GpuImage() { reset(); }

  VkImage get() const { return image_; }
  VkImageView view() const { return view_; }

 private:
  void reset();
  VkDevice device_ = VK_NULL_HANDLE;
  VkImage image_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
};

}  // namespace lungstream::viewer
