// The device's copy time: what a frame that only moves its bytes would cost.
#include <algorithm>
#include <chrono>
#include <vector>

#include "buffers.h"
#include "check.h"

namespace lungstream::vulkan {

Result<double> copy_time_ms(const Context& context, std::uint64_t bytes, bool to_host,
                            int repeats) {
  if (bytes == 0 || repeats < 1) return invalid_argument("copy_time_ms: nothing to copy");
  const Context::Impl& vk = context.impl();
  const detail::VulkanApi& api = *vk.api;
  const VkDevice device = vk.device.get();
  try {
    // Where the bytes would come from and go: GPU memory on a discrete GPU,
    // shared memory on unified ones (lavapipe), host memory for a readback.
    const bool discrete = vk.info.kind == DeviceKind::discrete;
    const auto from = discrete ? detail::Placement::device : detail::Placement::shared;
    const auto to = to_host ? detail::Placement::readback : from;
    const detail::Buffer source =
        detail::make_buffer(vk, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, from, "copy source");
    const detail::Buffer target =
        detail::make_buffer(vk, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, to, "copy target");
    VkCommandPoolCreateInfo pool_info{};
    pool_info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pool_info.queueFamilyIndex = vk.queue_family;
    VkCommandPool pool_handle = VK_NULL_HANDLE;
    detail::check(api.vkCreateCommandPool(device, &pool_info, nullptr, &pool_handle),
                  "vkCreateCommandPool");
    const detail::DeviceObject<VkCommandPool> pool(device, pool_handle, api.vkDestroyCommandPool);
    VkCommandBufferAllocateInfo allocate{};
    allocate.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    allocate.commandPool = pool_handle;
    allocate.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    allocate.commandBufferCount = 1;
    VkCommandBuffer command = VK_NULL_HANDLE;
    detail::check(api.vkAllocateCommandBuffers(device, &allocate, &command),
                  "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo begin{};
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    detail::check(api.vkBeginCommandBuffer(command, &begin), "vkBeginCommandBuffer");
    const VkBufferCopy region{0, 0, bytes};
    api.vkCmdCopyBuffer(command, source.get(), target.get(), 1, &region);
    detail::check(api.vkEndCommandBuffer(command), "vkEndCommandBuffer");
    VkFenceCreateInfo fence_info{};
    fence_info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    VkFence fence_handle = VK_NULL_HANDLE;
    detail::check(api.vkCreateFence(device, &fence_info, nullptr, &fence_handle), "vkCreateFence");
    const detail::DeviceObject<VkFence> fence(device, fence_handle, api.vkDestroyFence);

    std::vector<double> times;
    for (int run = 0; run <= repeats; ++run) {  // run 0 warms up
      detail::check(api.vkResetFences(device, 1, &fence_handle), "vkResetFences");
      VkSubmitInfo submit{};
      submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
      submit.commandBufferCount = 1;
      submit.pCommandBuffers = &command;
      const auto start = std::chrono::steady_clock::now();
      detail::check(api.vkQueueSubmit(vk.queue, 1, &submit, fence_handle), "vkQueueSubmit");
      detail::check(api.vkWaitForFences(device, 1, &fence_handle, VK_TRUE, 60'000'000'000ull),
                    "vkWaitForFences");
      const std::chrono::duration<double, std::milli> took =
          std::chrono::steady_clock::now() - start;
      if (run > 0) times.push_back(took.count());
    }
    std::nth_element(times.begin(), times.begin() + long(times.size() / 2), times.end());
    return times[times.size() / 2];
  } catch (const detail::VulkanError& e) {
    return detail::to_error(e);
  }
}

}  // namespace lungstream::vulkan
