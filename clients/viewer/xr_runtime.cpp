#include "xr_runtime.h"

#include <array>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace lungstream::viewer {
namespace {

// An extension function of the instance; throws XrFailure if the runtime has none.
template <typename Function>
Function xr_function(XrInstance instance, const char* name) {
  PFN_xrVoidFunction f = nullptr;
  xr_check(instance, xrGetInstanceProcAddr(instance, name, &f), name);
  return reinterpret_cast<Function>(f);
}

std::string version_text(XrVersion v) {
  return std::to_string(XR_VERSION_MAJOR(v)) + "." + std::to_string(XR_VERSION_MINOR(v));
}

std::int64_t ns_of(const timespec& t) { return std::int64_t(t.tv_sec) * 1'000'000'000 + t.tv_nsec; }

}  // namespace

std::string xr_result_name(XrInstance instance, XrResult result) {
  std::array<char, XR_MAX_RESULT_STRING_SIZE> name{};
  if (instance != XR_NULL_HANDLE && xrResultToString(instance, result, name.data()) == XR_SUCCESS)
    return name.data();
  switch (result) {
    case XR_ERROR_RUNTIME_UNAVAILABLE: return "XR_ERROR_RUNTIME_UNAVAILABLE";
    case XR_ERROR_RUNTIME_FAILURE: return "XR_ERROR_RUNTIME_FAILURE";
    case XR_ERROR_EXTENSION_NOT_PRESENT: return "XR_ERROR_EXTENSION_NOT_PRESENT";
    case XR_ERROR_INSTANCE_LOST: return "XR_ERROR_INSTANCE_LOST";
    default: return "XrResult " + std::to_string(int(result));
  }
}

void xr_check(XrInstance instance, XrResult result, const char* what) {
  if (XR_FAILED(result))
    throw XrFailure(std::string("--xr: ") + what + " failed (" + xr_result_name(instance, result) + ")");
}

Result<XrSystem> open_xr_system() {
  // The loader logs its own errors to stderr; ours is the one line that says
  // what failed. XR_LOADER_DEBUG set by the user still wins.
  setenv("XR_LOADER_DEBUG", "none", 0);
  const char* extensions[] = {XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME, XR_KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME};
  XrInstanceCreateInfo info{};
  info.type = XR_TYPE_INSTANCE_CREATE_INFO;
  std::strncpy(info.applicationInfo.applicationName, "lungstream-view", XR_MAX_APPLICATION_NAME_SIZE - 1);
  info.applicationInfo.apiVersion = XR_CURRENT_API_VERSION;
  info.enabledExtensionCount = 2;
  info.enabledExtensionNames = extensions;
  XrInstance instance = XR_NULL_HANDLE;
  if (XrResult r = xrCreateInstance(&info, &instance); XR_FAILED(r)) {
    if (r == XR_ERROR_EXTENSION_NOT_PRESENT)
      return io_error("--xr: the OpenXR runtime lacks XR_KHR_vulkan_enable2 or XR_KHR_convert_timespec_time");
    return io_error("--xr: no OpenXR runtime with Vulkan support is installed (" +
                    xr_result_name(XR_NULL_HANDLE, r) + "); use --offscreen");
  }
  XrSystem xr{XrInstanceOwner(instance), XR_NULL_SYSTEM_ID};
  XrSystemGetInfo system_info{};
  system_info.type = XR_TYPE_SYSTEM_GET_INFO;
  system_info.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
  if (XrResult r = xrGetSystem(instance, &system_info, &xr.system); XR_FAILED(r))
    return io_error("--xr: the OpenXR runtime has no headset (" + xr_result_name(instance, r) + ")");
  return xr;
}

Result<VulkanContext> create_vulkan_for(const XrSystem& xr) {
  const XrInstance instance = xr.instance.get();
  // The runtime must be asked for its requirements before any device is made.
  XrGraphicsRequirementsVulkan2KHR requirements{};
  requirements.type = XR_TYPE_GRAPHICS_REQUIREMENTS_VULKAN2_KHR;
  xr_check(instance,
           xr_function<PFN_xrGetVulkanGraphicsRequirements2KHR>(instance, "xrGetVulkanGraphicsRequirements2KHR")(
               instance, xr.system, &requirements),
           "xrGetVulkanGraphicsRequirements2KHR");
  const XrVersion ours = XR_MAKE_VERSION(1, 1, 0);
  if (ours < requirements.minApiVersionSupported)
    return Error{Error::Code::unsupported, "--xr: the OpenXR runtime needs Vulkan " +
                                               version_text(requirements.minApiVersionSupported) +
                                               "; lungstream-view uses 1.1"};

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "lungstream-view";
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo vk_info{};
  vk_info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  vk_info.pApplicationInfo = &app;
  XrVulkanInstanceCreateInfoKHR create{};
  create.type = XR_TYPE_VULKAN_INSTANCE_CREATE_INFO_KHR;
  create.systemId = xr.system;
  create.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
  create.vulkanCreateInfo = &vk_info;
  VkInstance vk_instance = VK_NULL_HANDLE;
  VkResult vk_result = VK_SUCCESS;
  const XrResult made = xr_function<PFN_xrCreateVulkanInstanceKHR>(instance, "xrCreateVulkanInstanceKHR")(
      instance, &create, &vk_instance, &vk_result);
  if (XR_FAILED(made) || vk_result != VK_SUCCESS)
    return Error{Error::Code::unsupported, "--xr: the runtime could not create a Vulkan instance (" +
                                               xr_result_name(instance, made) + ", VkResult " +
                                               std::to_string(int(vk_result)) + ")"};

  XrVulkanGraphicsDeviceGetInfoKHR device_info{};
  device_info.type = XR_TYPE_VULKAN_GRAPHICS_DEVICE_GET_INFO_KHR;
  device_info.systemId = xr.system;
  device_info.vulkanInstance = vk_instance;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  const XrResult found = xr_function<PFN_xrGetVulkanGraphicsDevice2KHR>(instance, "xrGetVulkanGraphicsDevice2KHR")(
      instance, &device_info, &physical);
  std::uint32_t families = 0;
  if (XR_SUCCEEDED(found)) vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, nullptr);
  std::vector<VkQueueFamilyProperties> queues(families);
  if (families > 0) vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, queues.data());
  std::uint32_t family = 0;
  while (family < families && !(queues[family].queueFlags & VK_QUEUE_GRAPHICS_BIT)) ++family;
  if (family == families) {
    vkDestroyInstance(vk_instance, nullptr);
    return Error{Error::Code::unsupported, "--xr: the headset's Vulkan device has no graphics queue (" +
                                               xr_result_name(instance, found) + ")"};
  }
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{};
  queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queue.queueFamilyIndex = family;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  VkDeviceCreateInfo vk_device_info{};
  vk_device_info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  vk_device_info.queueCreateInfoCount = 1;
  vk_device_info.pQueueCreateInfos = &queue;
  XrVulkanDeviceCreateInfoKHR device_create{};
  device_create.type = XR_TYPE_VULKAN_DEVICE_CREATE_INFO_KHR;
  device_create.systemId = xr.system;
  device_create.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
  device_create.vulkanPhysicalDevice = physical;
  device_create.vulkanCreateInfo = &vk_device_info;
  VkDevice device = VK_NULL_HANDLE;
  const XrResult device_made = xr_function<PFN_xrCreateVulkanDeviceKHR>(instance, "xrCreateVulkanDeviceKHR")(
      instance, &device_create, &device, &vk_result);
  if (XR_FAILED(device_made) || vk_result != VK_SUCCESS) {
    vkDestroyInstance(vk_instance, nullptr);
    return Error{Error::Code::unsupported, "--xr: the runtime could not create a Vulkan device (" +
                                               xr_result_name(instance, device_made) + ", VkResult " +
                                               std::to_string(int(vk_result)) + ")"};
  }
  return VulkanContext::adopt(vk_instance, physical, device, family);
}

std::int64_t realtime_ns_of(const XrSystem& xr, XrTime time) {
  const XrInstance instance = xr.instance.get();
  timespec monotonic{};
  xr_check(instance,
           xr_function<PFN_xrConvertTimeToTimespecTimeKHR>(instance, "xrConvertTimeToTimespecTimeKHR")(
               instance, time, &monotonic),
           "xrConvertTimeToTimespecTimeKHR");
  // The runtime's time is on CLOCK_MONOTONIC; the offset to the real-time clock is read now.
  timespec mono_now{}, real_now{};
  clock_gettime(CLOCK_MONOTONIC, &mono_now);
  clock_gettime(CLOCK_REALTIME, &real_now);
  return ns_of(monotonic) + (ns_of(real_now) - ns_of(mono_now));
}

}  // namespace lungstream::viewer
