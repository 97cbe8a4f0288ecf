// A Vulkan device lost while the viewer runs (a GPU reset, a driver crash or
// a hung submission) is the one Vulkan failure after setup that a user meets
// without a bug of ours: it is reported as one error line and exit 1, where
// every other failure after setup stays an internal error.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace lungstream::viewer {

// Thrown by vk_check (vulkan_context.h) for VK_ERROR_DEVICE_LOST.
class DeviceLost : public std::runtime_error {
 public:
  explicit DeviceLost(const std::string& call);
};

// Runs `mode` and returns its exit code; a DeviceLost escaping it is logged
// as one error line naming the call that saw it, and exits 1 (a device that
// could not be used). Other exceptions pass through.
int run_reporting_device_loss(const std::function<int()>& mode);

}  // namespace lungstream::viewer
