#include "renderer.h"

#include <array>
#include <cstdint>

namespace lungstream::viewer {

Renderer::Renderer(const VulkanContext& context, bool translucent)
    : context_(context), pass_(context), pipeline_(context, pass_.get(), translucent) {
  VkCommandBufferAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  alloc.commandPool = context.command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  vk_check(vkAllocateCommandBuffers(context.device(), &alloc, &commands_), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fence{};
  fence.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  vk_check(vkCreateFence(context.device(), &fence, nullptr, &fence_), "vkCreateFence");
}

Renderer::~Renderer() {
  vkDeviceWaitIdle(context_.device());
  vkDestroyFence(context_.device(), fence_, nullptr);
  vkFreeCommandBuffers(context_.device(), context_.command_pool(), 1, &commands_);
}

void Renderer::record(const OffscreenTarget& target, const MeshBuffers& mesh, const ViewConstants& view) {
  vk_check(vkResetCommandBuffer(commands_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(commands_, &begin), "vkBeginCommandBuffer");
  std::array<VkClearValue, 2> clear{};
  clear[0].color = {{0.0f, 0.0f, 0.0f, 1.0f}};  // black: what an optical see-through headset shows as clear
  clear[1].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo pass{};
  pass.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
  pass.renderPass = pass_.get();
  pass.framebuffer = target.framebuffer();
  pass.renderArea = {{0, 0}, target.extent()};
  pass.clearValueCount = std::uint32_t(clear.size());
  pass.pClearValues = clear.data();
  vkCmdBeginRenderPass(commands_, &pass, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0, 0, float(target.extent().width), float(target.extent().height), 0, 1};
  const VkRect2D scissor{{0, 0}, target.extent()};
  vkCmdSetViewport(commands_, 0, 1, &viewport);
  vkCmdSetScissor(commands_, 0, 1, &scissor);
  if (mesh.index_count() > 0) {
    vkCmdBindPipeline(commands_, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_.get());
    vkCmdPushConstants(commands_, pipeline_.layout(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(ViewConstants), &view);
    mesh.record_bind(commands_);
    vkCmdDrawIndexed(commands_, mesh.index_count(), 1, 0, 0, 0);
  }
  vkCmdEndRenderPass(commands_);
  target.record_readback(commands_);
  vk_check(vkEndCommandBuffer(commands_), "vkEndCommandBuffer");
}

void Renderer::submit() {
  VkSubmitInfo submit{};
  submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &commands_;
  vk_check(vkQueueSubmit(context_.queue(), 1, &submit, fence_), "vkQueueSubmit");
}

void Renderer::wait() {
  vk_check(vkWaitForFences(context_.device(), 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  vk_check(vkResetFences(context_.device(), 1, &fence_), "vkResetFences");
}

}  // namespace lungstream::viewer
