// A compute pipeline: its shader, descriptor layout (storage buffers at
// bindings 0..n-1) and push-constant range.
#pragma once

#include <cstdint>
#include <span>

#include "context_impl.h"

namespace lungstream::vulkan::detail {

struct ComputePipeline {
  DeviceObject<VkDescriptorSetLayout> set_layout;
  DeviceObject<VkPipelineLayout> layout;
  DeviceObject<VkPipeline> pipeline;
  std::uint32_t bindings = 0;
};

// Throws VulkanError when the driver refuses the shader or the layout.
ComputePipeline make_compute_pipeline(const Context::Impl& context,
                                      std::span<const std::uint32_t> spirv,
                                      std::uint32_t storage_bindings,
                                      std::uint32_t push_constant_bytes);

}  // namespace lungstream::vulkan::detail
