// The viewer's Vulkan device: an instance (optionally with the extensions a
// window or OpenXR asks for), a device with a graphics queue (a GPU before
// lavapipe), one
// queue and a command pool. Move-only; destroyed in reverse creation order.
#pragma once

#include <vulkan/vulkan.h>

#include <string>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::viewer {

// Throws when a Vulkan call fails after setup, naming `what`: DeviceLost
// (vulkan_errors.h) for a lost device, std::runtime_error otherwise (memory
// exhausted); the program's boundary reports either in one line.
void vk_check(VkResult result, const char* what);

class VulkanContext {
 public:
  // Error (unsupported): no loader, no instance, or no device with a graphics queue.
  static Result<VulkanContext> create(const std::vector<std::string>& instance_extensions = {},
                                      const std::vector<std::string>& device_extensions = {});
  // Adopts an instance and a device created elsewhere (by an OpenXR runtime,
  // which must create them itself): the context owns and destroys them.
  // `family` is the graphics queue family the device was created with; its
  // queue 0 is used. Throws on a Vulkan failure.
  static VulkanContext adopt(VkInstance instance, VkPhysicalDevice physical, VkDevice device, std::uint32_t family);
  VulkanContext(VulkanContext&& other) noexcept;
  VulkanContext& operator=(VulkanContext&&) = delete;
  VulkanContext(const VulkanContext&) = delete;
  ~VulkanContext();

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return family_; }
  VkCommandPool command_pool() const { return pool_; }
  const std::string& device_name() const { return name_; }
  // A memory type of `type_bits` with all of `flags`; throws if none.
  std::uint32_t memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags flags) const;

 private:
  VulkanContext() = default;
  void create_queue_and_pool();
  VkInstance instance_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t family_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::string name_;
};

}  // namespace lungstream::viewer
