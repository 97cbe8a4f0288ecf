// The OpenXR runtime's side of --xr: move-only owners of OpenXR handles,
// XrResult checks, the extension functions (looked up through the loader),
// and the Vulkan instance and device, which XR_KHR_vulkan_enable2 has the
// runtime create so they meet its requirements.
#pragma once

#define XR_USE_GRAPHICS_API_VULKAN
#define XR_USE_TIMESPEC
#include <vulkan/vulkan.h>

#include <ctime>
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>
#include <stdexcept>
#include <string>
#include <utility>

#include "lungstream/result.h"
#include "vulkan_context.h"

namespace lungstream::viewer {

// An OpenXR call that failed after setup (a lost session or instance, a
// runtime error): reported as one line, exit 1.
class XrFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The result's name (XR_ERROR_...), from the runtime when there is an instance.
std::string xr_result_name(XrInstance instance, XrResult result);
// Throws XrFailure naming `what` and the result when it failed.
void xr_check(XrInstance instance, XrResult result, const char* what);

// Owns one OpenXR handle; destroyed by `Destroy` (xrDestroyInstance, ...).
template <typename Handle, XrResult (*Destroy)(Handle)>
class XrOwner {
 public:
  XrOwner() = default;
  explicit XrOwner(Handle handle) : handle_(handle) {}
  XrOwner(XrOwner&& other) noexcept : handle_(std::exchange(other.handle_, XR_NULL_HANDLE)) {}
  XrOwner& operator=(XrOwner&& other) noexcept {
    std::swap(handle_, other.handle_);
    return *this;
  }
  XrOwner(const XrOwner&) = delete;
  XrOwner& operator=(const XrOwner&) = delete;
  ~XrOwner() {
    if (handle_ != XR_NULL_HANDLE) Destroy(handle_);
  }
  Handle get() const { return handle_; }

 private:
  Handle handle_ = XR_NULL_HANDLE;
};

using XrInstanceOwner = XrOwner<XrInstance, xrDestroyInstance>;
using XrSessionOwner = XrOwner<XrSession, xrDestroySession>;
using XrSpaceOwner = XrOwner<XrSpace, xrDestroySpace>;
using XrSwapchainOwner = XrOwner<XrSwapchain, xrDestroySwapchain>;

// The instance with XR_KHR_vulkan_enable2 and XR_KHR_convert_timespec_time,
// and its head-mounted system. Errors (io): no runtime, a runtime without
// those extensions, no headset (one line each).
struct XrSystem {
  XrInstanceOwner instance;
  XrSystemId system = XR_NULL_SYSTEM_ID;
};
Result<XrSystem> open_xr_system();

// The Vulkan instance and device the runtime creates for its system, owned
// by the context. Errors (unsupported): the runtime needs a Vulkan version we
// do not ask for, or it could not create them.
Result<VulkanContext> create_vulkan_for(const XrSystem& xr);

// An XrTime (the runtime's clock) as CLOCK_REALTIME ns, the client's clock
// the SDK maps to the server's.
std::int64_t realtime_ns_of(const XrSystem& xr, XrTime time);

}  // namespace lungstream::viewer
