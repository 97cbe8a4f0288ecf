// --xr: the OpenXR layer. It asks the loader for an instance with the Vulkan
// graphics binding and for a head-mounted system; everything it would draw is
// the offscreen mode's renderer.
#include <openxr/openxr.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <string>

#include "lungstream/program/program.h"
#include "modes.h"

namespace lungstream::viewer {
namespace {

std::string result_name(XrInstance instance, XrResult result) {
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

}  // namespace

int run_xr(const ViewOptions&, const ViewSetup&) {
  // The loader logs its own errors to stderr; ours is the one line that says
  // what failed. XR_LOADER_DEBUG set by the user still wins.
  setenv("XR_LOADER_DEBUG", "none", 0);
  const char* extensions[] = {"XR_KHR_vulkan_enable2"};
  XrInstanceCreateInfo info{};
  info.type = XR_TYPE_INSTANCE_CREATE_INFO;
  std::strncpy(info.applicationInfo.applicationName, "lungstream-view", XR_MAX_APPLICATION_NAME_SIZE - 1);
  info.applicationInfo.apiVersion = XR_CURRENT_API_VERSION;
  info.enabledExtensionCount = 1;
  info.enabledExtensionNames = extensions;
  XrInstance instance = XR_NULL_HANDLE;
  if (XrResult r = xrCreateInstance(&info, &instance); XR_FAILED(r)) {
    spdlog::error("--xr: no OpenXR runtime with Vulkan support is installed ({}); use --offscreen", result_name(XR_NULL_HANDLE, r));
    return program::kExitFailure;
  }
  XrSystemGetInfo system_info{};
  system_info.type = XR_TYPE_SYSTEM_GET_INFO;
  system_info.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
  XrSystemId system = XR_NULL_SYSTEM_ID;
  const XrResult r = xrGetSystem(instance, &system_info, &system);
  const std::string name = result_name(instance, r);
  xrDestroyInstance(instance);
  if (XR_FAILED(r)) {
    spdlog::error("--xr: the OpenXR runtime has no headset ({})", name);
    return program::kExitFailure;
  }
  spdlog::error("--xr: a headset is present, but this build has no OpenXR session loop yet; use --offscreen");
  return program::kExitFailure;
}

}  // namespace lungstream::viewer
