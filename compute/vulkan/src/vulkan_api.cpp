#include "vulkan_api.h"

#include <dlfcn.h>

#include <string>

namespace lungstream::vulkan::detail {

Result<std::shared_ptr<VulkanApi>> load_global_api() {
  void* loader = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);
  if (loader == nullptr) loader = dlopen("libvulkan.so", RTLD_NOW | RTLD_LOCAL);
  if (loader == nullptr)
    return Error{Error::Code::unsupported, "no Vulkan loader (libvulkan.so.1) on this machine"};
  auto api = std::make_shared<VulkanApi>();
  api->vkGetInstanceProcAddr =
      reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(loader, "vkGetInstanceProcAddr"));
  if (api->vkGetInstanceProcAddr == nullptr)
    return Error{Error::Code::unsupported, "the Vulkan loader has no vkGetInstanceProcAddr"};
#define LUNGSTREAM_VK_LOAD_GLOBAL(name) \
  api->name = reinterpret_cast<PFN_##name>(api->vkGetInstanceProcAddr(nullptr, #name));
  LUNGSTREAM_VK_GLOBAL_FUNCTIONS(LUNGSTREAM_VK_LOAD_GLOBAL)
#undef LUNGSTREAM_VK_LOAD_GLOBAL
  if (api->vkCreateInstance == nullptr)
    return Error{Error::Code::unsupported, "the Vulkan loader has no vkCreateInstance"};
  return api;
}

Status load_instance_api(VulkanApi& api, VkInstance instance) {
#define LUNGSTREAM_VK_LOAD_INSTANCE(name)                                              \
  api.name = reinterpret_cast<PFN_##name>(api.vkGetInstanceProcAddr(instance, #name)); \
  if (api.name == nullptr)                                                             \
    return Error{Error::Code::unsupported, std::string("the Vulkan driver lacks ") + #name};
  LUNGSTREAM_VK_INSTANCE_FUNCTIONS(LUNGSTREAM_VK_LOAD_INSTANCE)
#undef LUNGSTREAM_VK_LOAD_INSTANCE
  return Ok{};
}

}  // namespace lungstream::vulkan::detail
