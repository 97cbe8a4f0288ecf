#include "buffers.h"

#include "check.h"

namespace lungstream::vulkan::detail {

Buffer make_buffer(const Context::Impl& context, VkDeviceSize bytes, VkBufferUsageFlags usage,
                   Placement placement, const std::string& purpose) {
  const VulkanApi& vk = *context.api;
  const VkDevice device = context.device.get();
  const std::string what = purpose + " (" + std::to_string(bytes >> 20) + " MiB)";
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = bytes;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer handle = VK_NULL_HANDLE;
  check(vk.vkCreateBuffer(device, &info, nullptr, &handle), ("vkCreateBuffer for " + what).c_str());
  Buffer buffer;
  buffer.buffer = DeviceObject<VkBuffer>(device, handle, vk.vkDestroyBuffer);
  buffer.bytes = bytes;

  VkMemoryRequirements needs{};
  vk.vkGetBufferMemoryRequirements(device, handle, &needs);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (placement) {
    case Placement::device:
      required = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
      break;
    case Placement::shared:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT |
                  VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case Placement::readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
    case Placement::upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
  }
  const int type = context.memory_type(needs.memoryTypeBits, required, preferred);
  if (type < 0)
    throw VulkanError(VK_ERROR_OUT_OF_DEVICE_MEMORY, "finding a memory type for " + what);
  VkMemoryAllocateInfo allocate{};
  allocate.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  allocate.allocationSize = needs.size;
  allocate.memoryTypeIndex = static_cast<std::uint32_t>(type);
  VkDeviceMemory memory = VK_NULL_HANDLE;
  check(vk.vkAllocateMemory(device, &allocate, nullptr, &memory),
        ("vkAllocateMemory for " + what).c_str());
  buffer.memory = DeviceObject<VkDeviceMemory>(device, memory, vk.vkFreeMemory);
  check(vk.vkBindBufferMemory(device, handle, memory, 0),
        ("vkBindBufferMemory for " + what).c_str());

  const VkMemoryPropertyFlags flags =
      context.memory.memoryTypes[static_cast<std::uint32_t>(type)].propertyFlags;
  // Device buffers stay unmapped even where the memory is host-visible, so the
  // host reaches them only through copies, the same on every device.
  if ((flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) && placement != Placement::device) {
    check(vk.vkMapMemory(device, memory, 0, VK_WHOLE_SIZE, 0, &buffer.mapped),
          ("vkMapMemory for " + what).c_str());
    buffer.coherent = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  }
  return buffer;
}

void invalidate(const Context::Impl& context, const Buffer& buffer) {
  if (buffer.coherent || buffer.mapped == nullptr) return;
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = buffer.memory.get();
  range.size = VK_WHOLE_SIZE;
  check(context.api->vkInvalidateMappedMemoryRanges(context.device.get(), 1, &range),
        "vkInvalidateMappedMemoryRanges");
}

void flush(const Context::Impl& context, const Buffer& buffer) {
  if (buffer.coherent || buffer.mapped == nullptr) return;
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = buffer.memory.get();
  range.size = VK_WHOLE_SIZE;
  check(context.api->vkFlushMappedMemoryRanges(context.device.get(), 1, &range),
        "vkFlushMappedMemoryRanges");
}

}  // namespace lungstream::vulkan::detail
