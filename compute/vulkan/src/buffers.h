// Buffers with their memory, mapped when the host can see them.
#pragma once

#include <string>

#include "context_impl.h"

namespace lungstream::vulkan::detail {

struct Buffer {
  DeviceObject<VkBuffer> buffer;
  DeviceObject<VkDeviceMemory> memory;
  void* mapped = nullptr;  // non-null for host-visible memory other than Placement::device
  VkDeviceSize bytes = 0;
  bool coherent = true;
  VkBuffer get() const { return buffer.get(); }
};

enum class Placement {
  device,    // GPU memory; the host never touches it
  shared,    // host-visible GPU memory (unified-memory devices, lavapipe)
  readback,  // host memory the GPU copies into, cached for reading
  upload,    // host memory the host writes once, for a copy to the GPU
};

// Creates and binds a buffer. Throws VulkanError (naming `purpose` and the
// size) when the device cannot make or back it.
Buffer make_buffer(const Context::Impl& context, VkDeviceSize bytes, VkBufferUsageFlags usage,
                   Placement placement, const std::string& purpose);

// Makes the GPU's writes visible to the host (non-coherent memory only).
void invalidate(const Context::Impl& context, const Buffer& buffer);
// Makes the host's writes visible to the GPU (non-coherent memory only).
void flush(const Context::Impl& context, const Buffer& buffer);

}  // namespace lungstream::vulkan::detail
