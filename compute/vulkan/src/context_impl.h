// What the module's other files need of a Context.
#pragma once

#include <memory>

#include "handles.h"
#include "lungstream/vulkan/vulkan.h"

namespace lungstream::vulkan {

struct Context::Impl {
  std::shared_ptr<detail::VulkanApi> api;  // first: the function pointers outlive every handle
  detail::InstanceOwner instance;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  DeviceInfo info;
  VkPhysicalDeviceMemoryProperties memory{};
  std::uint32_t queue_family = 0;
  detail::DeviceOwner device;
  VkQueue queue = VK_NULL_HANDLE;

  // The index of a memory type allowed by `type_bits` with all of `required`
  // and as many of `preferred` as possible, or -1.
  int memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags required,
                  VkMemoryPropertyFlags preferred) const;
};

}  // namespace lungstream::vulkan
