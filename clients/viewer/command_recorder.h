// A primary command buffer and the fence of its submission, used one
// submission at a time: begin(), record into it, submit(), wait().
#pragma once

#include "vulkan_context.h"

namespace lungstream::viewer {

class CommandRecorder {
 public:
  // Throws on a Vulkan failure, as every call below.
  explicit CommandRecorder(const VulkanContext& context);
  CommandRecorder(const CommandRecorder&) = delete;
  CommandRecorder& operator=(const CommandRecorder&) = delete;
  ~CommandRecorder();  // waits for the device to be idle first

  // Reset and begun for one submission.
  VkCommandBuffer begin();
  // Ends the recording and submits it, signalling the fence; `info` may
  // carry semaphores (its command buffer is set here).
  void submit(VkSubmitInfo info = {VK_STRUCTURE_TYPE_SUBMIT_INFO, nullptr, 0, nullptr, nullptr, 0, nullptr, 0,
                                   nullptr});
  // Waits for the submission's fence, then resets it.
  void wait();

 private:
  const VulkanContext& context_;
  VkCommandBuffer commands_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

}  // namespace lungstream::viewer
