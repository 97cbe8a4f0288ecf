#include "command_recorder.h"

namespace lungstream::viewer {

CommandRecorder::CommandRecorder(const VulkanContext& context) : context_(context) {
  VkCommandBufferAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  alloc.commandPool = context.command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  vk_check(vkAllocateCommandBuffers(context.device(), &alloc, &commands_), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fence{};
  fence.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  if (VkResult r = vkCreateFence(context.device(), &fence, nullptr, &fence_); r != VK_SUCCESS) {
    vkFreeCommandBuffers(context.device(), context.command_pool(), 1, &commands_);
    vk_check(r, "vkCreateFence");
  }
}

CommandRecorder::~CommandRecorder() {
  vkDeviceWaitIdle(context_.device());
  vkDestroyFence(context_.device(), fence_, nullptr);
  vkFreeCommandBuffers(context_.device(), context_.command_pool(), 1, &commands_);
}

VkCommandBuffer CommandRecorder::begin() {
  vk_check(vkResetCommandBuffer(commands_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(commands_, &begin), "vkBeginCommandBuffer");
  return commands_;
}

void CommandRecorder::submit(VkSubmitInfo info) {
  vk_check(vkEndCommandBuffer(commands_), "vkEndCommandBuffer");
  info.commandBufferCount = 1;
  info.pCommandBuffers = &commands_;
  vk_check(vkQueueSubmit(context_.queue(), 1, &info, fence_), "vkQueueSubmit");
}

void CommandRecorder::wait() {
  vk_check(vkWaitForFences(context_.device(), 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  vk_check(vkResetFences(context_.device(), 1, &fence_), "vkResetFences");
}

}  // namespace lungstream::viewer
