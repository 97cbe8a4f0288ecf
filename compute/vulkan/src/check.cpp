#include "check.h"

namespace lungstream::vulkan::detail {

std::string result_name(VkResult result) {
  switch (result) {
#define LUNGSTREAM_VK_RESULT(name) \
  case name:                       \
    return #name;
    LUNGSTREAM_VK_RESULT(VK_SUCCESS)
    LUNGSTREAM_VK_RESULT(VK_NOT_READY)
    LUNGSTREAM_VK_RESULT(VK_TIMEOUT)
    LUNGSTREAM_VK_RESULT(VK_INCOMPLETE)
    LUNGSTREAM_VK_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    LUNGSTREAM_VK_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    LUNGSTREAM_VK_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    LUNGSTREAM_VK_RESULT(VK_ERROR_DEVICE_LOST)
    LUNGSTREAM_VK_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    LUNGSTREAM_VK_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    LUNGSTREAM_VK_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    LUNGSTREAM_VK_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    LUNGSTREAM_VK_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    LUNGSTREAM_VK_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    LUNGSTREAM_VK_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    LUNGSTREAM_VK_RESULT(VK_ERROR_FRAGMENTED_POOL)
    LUNGSTREAM_VK_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    LUNGSTREAM_VK_RESULT(VK_ERROR_UNKNOWN)
#undef LUNGSTREAM_VK_RESULT
    default:
      return "VkResult(" + std::to_string(static_cast<int>(result)) + ")";
  }
}

std::string result_meaning(VkResult result) {
  switch (result) {
    case VK_ERROR_OUT_OF_HOST_MEMORY:
      return "out of system memory";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
      return "out of GPU memory";
    case VK_ERROR_DEVICE_LOST:
      return "the GPU was lost: reset, crashed or removed";
    case VK_ERROR_INCOMPATIBLE_DRIVER:
      return "no driver supports the Vulkan version asked for";
    case VK_ERROR_INITIALIZATION_FAILED:
      return "the driver could not initialise";
    case VK_TIMEOUT:
      return "the GPU did not finish in time";
    case VK_ERROR_MEMORY_MAP_FAILED:
      return "GPU memory could not be mapped";
    default:
      return "unexpected Vulkan result";
  }
}

}  // namespace lungstream::vulkan::detail
