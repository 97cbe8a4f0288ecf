#include "pipeline.h"

#include <vector>

#include "check.h"

namespace lungstream::vulkan::detail {

ComputePipeline make_compute_pipeline(const Context::Impl& context,
                                      std::span<const std::uint32_t> spirv,
                                      std::uint32_t storage_bindings,
                                      std::uint32_t push_constant_bytes) {
  const VulkanApi& vk = *context.api;
  const VkDevice device = context.device.get();
  ComputePipeline result;
  result.bindings = storage_bindings;

  std::vector<VkDescriptorSetLayoutBinding> bindings(storage_bindings);
  for (std::uint32_t i = 0; i < storage_bindings; ++i)
    bindings[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo set_info{};
  set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  set_info.bindingCount = storage_bindings;
  set_info.pBindings = bindings.data();
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  check(vk.vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout),
        "vkCreateDescriptorSetLayout");
  result.set_layout =
      DeviceObject<VkDescriptorSetLayout>(device, set_layout, vk.vkDestroyDescriptorSetLayout);

  const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes};
  VkPipelineLayoutCreateInfo layout_info{};
  layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &push;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  check(vk.vkCreatePipelineLayout(device, &layout_info, nullptr, &layout),
        "vkCreatePipelineLayout");
  result.layout = DeviceObject<VkPipelineLayout>(device, layout, vk.vkDestroyPipelineLayout);

  VkShaderModuleCreateInfo module_info{};
  module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  module_info.codeSize = spirv.size_bytes();
  module_info.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  check(vk.vkCreateShaderModule(device, &module_info, nullptr, &module), "vkCreateShaderModule");
  const DeviceObject<VkShaderModule> shader(device, module, vk.vkDestroyShaderModule);

  VkComputePipelineCreateInfo pipeline_info{};
  pipeline_info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  pipeline_info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                         nullptr,
                         0,
                         VK_SHADER_STAGE_COMPUTE_BIT,
                         module,
                         "main",
                         nullptr};
  pipeline_info.layout = layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  check(vk.vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &pipeline_info, nullptr, &pipeline),
        "vkCreateComputePipelines");
  result.pipeline = DeviceObject<VkPipeline>(device, pipeline, vk.vkDestroyPipeline);
  return result;
}

}  // namespace lungstream::vulkan::detail
