// VkResult handling: inside the module a failed call throws VulkanError; the
// public functions catch it once and return it as an Error naming the call.
#pragma once

#include <stdexcept>
#include <string>

#include "lungstream/result.h"
#include "vulkan_api.h"

namespace lungstream::vulkan::detail {

// "VK_ERROR_DEVICE_LOST" and the like; "VkResult(N)" for codes it does not know.
std::string result_name(VkResult result);
// What a user should make of it, e.g. "the GPU was lost (reset, crashed or removed)".
std::string result_meaning(VkResult result);

class VulkanError : public std::runtime_error {
 public:
  VulkanError(VkResult result, const std::string& what)
      : std::runtime_error(what + " failed: " + result_name(result) + " (" +
                           result_meaning(result) + ")"),
        result_(result) {}
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

inline void check(VkResult result, const char* what) {
  if (result != VK_SUCCESS) throw VulkanError(result, what);
}

// The Error a public function returns for a VulkanError.
inline Error to_error(const VulkanError& e) {
  return Error{Error::Code::unsupported, std::string("Vulkan: ") + e.what()};
}

}  // namespace lungstream::vulkan::detail
