#include "vulkan_errors.h"

#include <spdlog/spdlog.h>

#include "lungstream/program/program.h"
#include "vulkan_context.h"

namespace lungstream::viewer {

DeviceLost::DeviceLost(const std::string& call)
    : std::runtime_error("the Vulkan device was lost (VK_ERROR_DEVICE_LOST from " + call +
                         "): the GPU was reset or its driver failed; the frames written so far are kept") {}

void vk_check(VkResult result, const char* what) {
  if (result == VK_SUCCESS) return;
  if (result == VK_ERROR_DEVICE_LOST) throw DeviceLost(what);
  throw std::runtime_error(std::string(what) + " failed (VkResult " + std::to_string(int(result)) + ")");
}

int run_reporting_device_loss(const std::function<int()>& mode) {
  try {
    return mode();
  } catch (const DeviceLost& lost) {
    spdlog::error("{}", lost.what());
    return program::kExitFailure;
  }
}

}  // namespace lungstream::viewer
