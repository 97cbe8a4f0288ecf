// Move-only owners of Vulkan handles. Declare them in creation order so that
// destruction runs in reverse.
#pragma once

#include <utility>

#include "vulkan_api.h"

namespace lungstream::vulkan::detail {

// A handle created from a VkDevice and destroyed by vkDestroyX(device, handle, nullptr)
// (vkFreeMemory has the same shape).
template <typename Handle>
class DeviceObject {
 public:
  using Destroy = void (*)(VkDevice, Handle, const VkAllocationCallbacks*);
  DeviceObject() = default;
  DeviceObject(VkDevice device, Handle handle, Destroy destroy)
      : device_(device), handle_(handle), destroy_(destroy) {}
  DeviceObject(DeviceObject&& other) noexcept { *this = std::move(other); }
  DeviceObject& operator=(DeviceObject&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = std::exchange(other.device_, VK_NULL_HANDLE);
      handle_ = std::exchange(other.handle_, VK_NULL_HANDLE);
      destroy_ = std::exchange(other.destroy_, nullptr);
    }
    return *this;
  }
  DeviceObject(const DeviceObject&) = delete;
  DeviceObject& operator=(const DeviceObject&) = delete;
  ~DeviceObject() { reset(); }

  Handle get() const { return handle_; }
  void reset() {
    if (handle_ != VK_NULL_HANDLE && destroy_ != nullptr) destroy_(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Handle handle_ = VK_NULL_HANDLE;
  Destroy destroy_ = nullptr;
};

// VkInstance and VkDevice destroy themselves with their own signatures.
class InstanceOwner {
 public:
  InstanceOwner() = default;
  InstanceOwner(VkInstance instance, PFN_vkDestroyInstance destroy)
      : instance_(instance), destroy_(destroy) {}
  InstanceOwner(InstanceOwner&& other) noexcept
      : instance_(std::exchange(other.instance_, VK_NULL_HANDLE)), destroy_(other.destroy_) {}
  InstanceOwner(const InstanceOwner&) = delete;
  InstanceOwner& operator=(const InstanceOwner&) = delete;
  InstanceOwner& operator=(InstanceOwner&& other) noexcept {
    if (this != &other) {
      reset();
      instance_ = std::exchange(other.instance_, VK_NULL_HANDLE);
      destroy_ = other.destroy_;
    }
    return *this;
  }
  ~InstanceOwner() { reset(); }
  void reset() {
    if (instance_ != VK_NULL_HANDLE && destroy_ != nullptr) destroy_(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
  VkInstance get() const { return instance_; }
  void set_destroy(PFN_vkDestroyInstance destroy) { destroy_ = destroy; }

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  PFN_vkDestroyInstance destroy_ = nullptr;
};

class DeviceOwner {
 public:
  DeviceOwner() = default;
  DeviceOwner(VkDevice device, PFN_vkDestroyDevice destroy) : device_(device), destroy_(destroy) {}
  DeviceOwner(DeviceOwner&& other) noexcept
      : device_(std::exchange(other.device_, VK_NULL_HANDLE)), destroy_(other.destroy_) {}
  DeviceOwner(const DeviceOwner&) = delete;
  DeviceOwner& operator=(const DeviceOwner&) = delete;
  DeviceOwner& operator=(DeviceOwner&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = std::exchange(other.device_, VK_NULL_HANDLE);
      destroy_ = other.destroy_;
    }
    return *this;
  }
  ~DeviceOwner() { reset(); }
  void reset() {
    if (device_ != VK_NULL_HANDLE && destroy_ != nullptr) destroy_(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  VkDevice get() const { return device_; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  PFN_vkDestroyDevice destroy_ = nullptr;
};

}  // namespace lungstream::vulkan::detail
