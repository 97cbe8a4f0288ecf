// Instance, device selection and the logical device.
#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>

#include "check.h"
#include "context_impl.h"

namespace lungstream::vulkan {
namespace {

DeviceKind kind_of(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceKind::discrete;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceKind::integrated;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceKind::virtual_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceKind::cpu;
    default:
      return DeviceKind::other;
  }
}

// Lower is better: the order of choose_device.
int preference(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::discrete:
      return 0;
    case DeviceKind::integrated:
      return 1;
    case DeviceKind::virtual_gpu:
      return 2;
    case DeviceKind::cpu:
      return 3;
    default:
      return 4;
  }
}

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

struct Instance {
  std::shared_ptr<detail::VulkanApi> api;
  detail::InstanceOwner owner;
  std::vector<VkPhysicalDevice> physical;
  std::vector<DeviceInfo> devices;
};

Result<Instance> open_instance() {
  auto api = detail::load_global_api();
  if (!api) return api.error();
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "lungstream";
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo create{};
  create.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  create.pApplicationInfo = &app;
  VkInstance handle = VK_NULL_HANDLE;
  const VkResult created = (*api)->vkCreateInstance(&create, nullptr, &handle);
  if (created != VK_SUCCESS)
    return Error{Error::Code::unsupported,
                 "Vulkan: vkCreateInstance failed: " + detail::result_name(created) + " (" +
                     detail::result_meaning(created) + ")"};
  Instance instance{*api, detail::InstanceOwner(handle, nullptr), {}, {}};
  if (auto loaded = detail::load_instance_api(*instance.api, handle); !loaded) {
    // Without vkDestroyInstance the handle can only leak; the process is about
    // to fall back to the CPU anyway.
    return loaded.error();
  }
  instance.owner.set_destroy(instance.api->vkDestroyInstance);
  std::uint32_t count = 0;
  instance.api->vkEnumeratePhysicalDevices(handle, &count, nullptr);
  if (count == 0) return Error{Error::Code::unsupported, "Vulkan: no device on this machine"};
  instance.physical.resize(count);
  instance.api->vkEnumeratePhysicalDevices(handle, &count, instance.physical.data());
  for (std::uint32_t i = 0; i < count; ++i) {
    VkPhysicalDeviceProperties p{};
    instance.api->vkGetPhysicalDeviceProperties(instance.physical[i], &p);
    DeviceInfo info;
    info.index = i;
    info.name = p.deviceName;
    info.kind = kind_of(p.deviceType);
    info.api_version = p.apiVersion;
    info.max_storage_buffer_range = p.limits.maxStorageBufferRange;
    info.max_workgroups_x = p.limits.maxComputeWorkGroupCount[0];
    info.storage_offset_alignment =
        static_cast<std::uint32_t>(p.limits.minStorageBufferOffsetAlignment);
    VkPhysicalDeviceFeatures features{};
    instance.api->vkGetPhysicalDeviceFeatures(instance.physical[i], &features);
    info.float64 = features.shaderFloat64 == VK_TRUE;
    instance.devices.push_back(std::move(info));
  }
  return instance;
}

}  // namespace

std::string_view kind_name(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::discrete:
      return "discrete";
    case DeviceKind::integrated:
      return "integrated";
    case DeviceKind::virtual_gpu:
      return "virtual";
    case DeviceKind::cpu:
      return "cpu";
    default:
      return "other";
  }
}

std::string DeviceInfo::describe() const {
  return name + " (" + std::string(kind_name(kind)) + ", Vulkan " +
         std::to_string(VK_API_VERSION_MAJOR(api_version)) + "." +
         std::to_string(VK_API_VERSION_MINOR(api_version)) + ", index " + std::to_string(index) +
         ")";
}

Result<std::vector<DeviceInfo>> list_devices() {
  auto instance = open_instance();
  if (!instance) return instance.error();
  return instance->devices;
}

Result<std::size_t> choose_device(const std::vector<DeviceInfo>& devices,
                                  std::string_view request) {
  if (devices.empty()) return Error{Error::Code::unsupported, "Vulkan: no device on this machine"};
  if (request.empty()) {
    const auto best = std::min_element(devices.begin(), devices.end(), [](auto& a, auto& b) {
      return preference(a.kind) < preference(b.kind);
    });
    return static_cast<std::size_t>(best - devices.begin());
  }
  std::size_t index = 0;
  const auto [end, ec] = std::from_chars(request.data(), request.data() + request.size(), index);
  if (ec == std::errc() && end == request.data() + request.size()) {
    if (index < devices.size()) return index;
    return invalid_argument("--gpu " + std::string(request) + ": there are only " +
                            std::to_string(devices.size()) + " Vulkan devices");
  }
  std::string names;
  for (std::size_t i = 0; i < devices.size(); ++i) {
    if (lower(devices[i].name).find(lower(request)) != std::string::npos) return i;
    names += (i ? ", " : "") + devices[i].name;
  }
  return invalid_argument("--gpu " + std::string(request) + ": no Vulkan device matches; have " +
                          names);
}

int Context::Impl::memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags required,
                               VkMemoryPropertyFlags preferred) const {
  int best = -1, best_score = -1;
  for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
    const VkMemoryPropertyFlags flags = memory.memoryTypes[i].propertyFlags;
    if ((type_bits & (1u << i)) == 0 || (flags & required) != required) continue;
    const int score = std::popcount(static_cast<unsigned>(flags & preferred));
    if (score > best_score) best = static_cast<int>(i), best_score = score;
  }
  return best;
}

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;
const DeviceInfo& Context::device() const { return impl_->info; }

Result<std::shared_ptr<Context>> Context::create(std::string_view gpu_request) {
  auto instance = open_instance();
  if (!instance) return instance.error();
  auto chosen = choose_device(instance->devices, gpu_request);
  if (!chosen) return chosen.error();
  auto impl = std::make_unique<Impl>();
  impl->api = instance->api;
  impl->instance = std::move(instance->owner);
  impl->physical_device = instance->physical[*chosen];
  impl->info = instance->devices[*chosen];
  const detail::VulkanApi& vk = *impl->api;
  vk.vkGetPhysicalDeviceMemoryProperties(impl->physical_device, &impl->memory);

  std::uint32_t families = 0;
  vk.vkGetPhysicalDeviceQueueFamilyProperties(impl->physical_device, &families, nullptr);
  std::vector<VkQueueFamilyProperties> properties(families);
  vk.vkGetPhysicalDeviceQueueFamilyProperties(impl->physical_device, &families, properties.data());
  // A compute queue without graphics is the GPU's async-compute engine: prefer it.
  int compute = -1;
  for (std::uint32_t i = 0; i < families; ++i) {
    if ((properties[i].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) continue;
    if (compute < 0 || (properties[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) == 0)
      compute = static_cast<int>(i);
  }
  if (compute < 0)
    return Error{Error::Code::unsupported, "Vulkan: " + impl->info.name + " has no compute queue"};
  impl->queue_family = static_cast<std::uint32_t>(compute);

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{};
  queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queue.queueFamilyIndex = impl->queue_family;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  VkDeviceCreateInfo create{};
  create.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  create.queueCreateInfoCount = 1;
  create.pQueueCreateInfos = &queue;
  VkPhysicalDeviceFeatures enabled{};
  enabled.shaderFloat64 = impl->info.float64 ? VK_TRUE : VK_FALSE;
  create.pEnabledFeatures = &enabled;
  VkDevice device = VK_NULL_HANDLE;
  const VkResult made = vk.vkCreateDevice(impl->physical_device, &create, nullptr, &device);
  if (made != VK_SUCCESS)
    return Error{Error::Code::unsupported, "Vulkan: vkCreateDevice on " + impl->info.name +
                                               " failed: " + detail::result_name(made)};
  impl->device = detail::DeviceOwner(device, vk.vkDestroyDevice);
  vk.vkGetDeviceQueue(device, impl->queue_family, 0, &impl->queue);
  return std::shared_ptr<Context>(new Context(std::move(impl)));
}

}  // namespace lungstream::vulkan
