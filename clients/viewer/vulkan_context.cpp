#include "vulkan_context.h"

#include <stdexcept>
#include <utility>

namespace lungstream::viewer {
namespace {

std::vector<const char*> c_strings(const std::vector<std::string>& names) {
  std::vector<const char*> out;
  for (const std::string& n : names) out.push_back(n.c_str());
  return out;
}

std::string device_name_of(VkPhysicalDevice physical) {
  VkPhysicalDeviceProperties properties;
  vkGetPhysicalDeviceProperties(physical, &properties);
  return properties.deviceName;
}

}  // namespace

Result<VulkanContext> VulkanContext::create(const std::vector<std::string>& instance_extensions,
                                            const std::vector<std::string>& device_extensions) {
  VulkanContext c;
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "lungstream-view";
  app.apiVersion = VK_API_VERSION_1_1;
  const auto instance_names = c_strings(instance_extensions);
  VkInstanceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  info.pApplicationInfo = &app;
  info.enabledExtensionCount = std::uint32_t(instance_names.size());
  info.ppEnabledExtensionNames = instance_names.data();
  if (VkResult r = vkCreateInstance(&info, nullptr, &c.instance_); r != VK_SUCCESS)
    return Error{Error::Code::unsupported, "Vulkan: no instance (VkResult " + std::to_string(int(r)) + ")"};

  std::uint32_t count = 0;
  vkEnumeratePhysicalDevices(c.instance_, &count, nullptr);
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(c.instance_, &count, devices.data());
  // A real GPU before a CPU implementation (lavapipe) when a machine has both.
  const auto rank = [](VkPhysicalDeviceType type) {
    switch (type) {
      case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
      case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
      case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
      case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
      default: return 4;
    }
  };
  int best = 5;
  for (VkPhysicalDevice device : devices) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(device, &props);
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &families, nullptr);
    std::vector<VkQueueFamilyProperties> queues(families);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &families, queues.data());
    for (std::uint32_t f = 0; f < families; ++f)
      if ((queues[f].queueFlags & VK_QUEUE_GRAPHICS_BIT) && rank(props.deviceType) < best) {
        best = rank(props.deviceType);
        c.physical_ = device;
        c.family_ = f;
        break;
      }
  }
  if (c.physical_ == VK_NULL_HANDLE) return Error{Error::Code::unsupported, "Vulkan: no device with a graphics queue"};
  c.name_ = device_name_of(c.physical_);

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{};
  queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queue.queueFamilyIndex = c.family_;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  const auto device_names = c_strings(device_extensions);
  VkDeviceCreateInfo device_info{};
  device_info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue;
  device_info.enabledExtensionCount = std::uint32_t(device_names.size());
  device_info.ppEnabledExtensionNames = device_names.data();
  if (VkResult r = vkCreateDevice(c.physical_, &device_info, nullptr, &c.device_); r != VK_SUCCESS)
    return Error{Error::Code::unsupported, c.name_ + ": no Vulkan device (VkResult " + std::to_string(int(r)) + ")"};
  c.create_queue_and_pool();
  return c;
}

VulkanContext VulkanContext::adopt(VkInstance instance, VkPhysicalDevice physical, VkDevice device,
                                   std::uint32_t family) {
  VulkanContext c;
  c.instance_ = instance;
  c.physical_ = physical;
  c.device_ = device;
  c.family_ = family;
  c.name_ = device_name_of(physical);
  c.create_queue_and_pool();
  return c;
}

void VulkanContext::create_queue_and_pool() {
  vkGetDeviceQueue(device_, family_, 0, &queue_);
  VkCommandPoolCreateInfo pool{};
  pool.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = family_;
  vk_check(vkCreateCommandPool(device_, &pool, nullptr, &pool_), "vkCreateCommandPool");
}

VulkanContext::VulkanContext(VulkanContext&& o) noexcept
    : instance_(std::exchange(o.instance_, VK_NULL_HANDLE)),
      physical_(o.physical_),
      device_(std::exchange(o.device_, VK_NULL_HANDLE)),
      queue_(o.queue_),
      family_(o.family_),
      pool_(std::exchange(o.pool_, VK_NULL_HANDLE)),
      name_(std::move(o.name_)) {}

VulkanContext::~VulkanContext() {
  if (device_ != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(device_);
    if (pool_ != VK_NULL_HANDLE) vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
}

std::uint32_t VulkanContext::memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags flags) const {
  VkPhysicalDeviceMemoryProperties memory;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory);
  for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i)
    if ((type_bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & flags) == flags) return i;
  throw std::runtime_error("Vulkan: no memory type with the properties asked for");
}

}  // namespace lungstream::viewer
