// --xr: the OpenXR session loop, kept thin. The runtime gives the Vulkan
// device (xr_runtime), a stereo swapchain per eye, each frame's predicted
// display time and the eyes' poses and fields of view; everything else is the
// offscreen mode's code: the lung sampled at that display time
// (sample_frame), drawn by the Renderer into an offscreen target per eye,
// then copied into the eye's swapchain image.
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "frame_view.h"
#include "image_copy.h"
#include "lungstream/program/program.h"
#include "modes.h"
#include "renderer.h"
#include "xr_runtime.h"

namespace lungstream::viewer {
namespace {

constexpr XrViewConfigurationType kStereo = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;

// The eye's view of the world (mm) from its pose in the reference space
// (metres): the inverse of [R(q) | 1000 p].
Matrix4 eye_from_pose(const XrPosef& pose) {
  const double x = double(pose.orientation.x), y = double(pose.orientation.y), z = double(pose.orientation.z),
               w = double(pose.orientation.w);
  const std::array<std::array<double, 3>, 3> r{{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                                                {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                                                {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
  const std::array<double, 3> p{1000.0 * double(pose.position.x), 1000.0 * double(pose.position.y),
                                1000.0 * double(pose.position.z)};
  Matrix4 m{};
  for (std::size_t row = 0; row < 3; ++row) {
    for (std::size_t col = 0; col < 3; ++col) m[row * 4 + col] = r[col][row];
    m[row * 4 + 3] = -(r[0][row] * p[0] + r[1][row] * p[1] + r[2][row] * p[2]);
  }
  m[15] = 1;
  return m;
}

FieldOfView fov_of(const XrFovf& f) {
  return {double(f.angleLeft), double(f.angleRight), double(f.angleUp), double(f.angleDown)};
}

// The first format of ours the runtime offers for its swapchains: sRGB
// first, so the compositor shows the offscreen image's bytes as the PNGs do.
std::int64_t swapchain_format(XrSession session) {
  std::uint32_t count = 0;
  xr_check(XR_NULL_HANDLE, xrEnumerateSwapchainFormats(session, 0, &count, nullptr), "xrEnumerateSwapchainFormats");
  std::vector<std::int64_t> offered(count);
  xr_check(XR_NULL_HANDLE, xrEnumerateSwapchainFormats(session, count, &count, offered.data()),
           "xrEnumerateSwapchainFormats");
  for (VkFormat f :
       {VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM})
    for (std::int64_t o : offered)
      if (o == f) return o;
  throw XrFailure("--xr: the runtime offers no 8-bit RGBA or BGRA swapchain format");
}

// One eye: its swapchain, the images in it, and the offscreen target drawn first.
struct EyeSwapchain {
  XrSwapchainOwner swapchain;
  VkExtent2D extent{};
  CopyPixels copy = CopyPixels::convert;  // bytes where the format has the target's byte order
  std::vector<XrSwapchainImageVulkan2KHR> images;
  std::unique_ptr<OffscreenTarget> target;
};

EyeSwapchain create_eye(XrSession session, const XrViewConfigurationView& view, std::int64_t format,
                        const VulkanContext& context, const Renderer& renderer) {
  EyeSwapchain eye;
  eye.extent = {view.recommendedImageRectWidth, view.recommendedImageRectHeight};
  if (format == VK_FORMAT_R8G8B8A8_SRGB || format == VK_FORMAT_R8G8B8A8_UNORM) eye.copy = CopyPixels::bytes;
  XrSwapchainCreateInfo info{};
  info.type = XR_TYPE_SWAPCHAIN_CREATE_INFO;
  info.usageFlags = XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT | XR_SWAPCHAIN_USAGE_TRANSFER_DST_BIT;
  info.format = format;
  info.sampleCount = 1;
  info.width = eye.extent.width;
  info.height = eye.extent.height;
  info.faceCount = 1;
  info.arraySize = 1;
  info.mipCount = 1;
  XrSwapchain swapchain = XR_NULL_HANDLE;
  xr_check(XR_NULL_HANDLE, xrCreateSwapchain(session, &info, &swapchain), "xrCreateSwapchain");
  eye.swapchain = XrSwapchainOwner(swapchain);
  std::uint32_t count = 0;
  xr_check(XR_NULL_HANDLE, xrEnumerateSwapchainImages(swapchain, 0, &count, nullptr), "xrEnumerateSwapchainImages");
  eye.images.resize(count, {XR_TYPE_SWAPCHAIN_IMAGE_VULKAN2_KHR, nullptr, VK_NULL_HANDLE});
  xr_check(XR_NULL_HANDLE,
           xrEnumerateSwapchainImages(swapchain, count, &count,
                                      reinterpret_cast<XrSwapchainImageBaseHeader*>(eye.images.data())),
           "xrEnumerateSwapchainImages");
  eye.target = std::make_unique<OffscreenTarget>(context, renderer.render_pass(), eye.extent);
  return eye;
}

// STAGE (the room's floor) where the runtime has it, else LOCAL (where the head started).
XrSpaceOwner reference_space(XrSession session) {
  std::uint32_t count = 0;
  xr_check(XR_NULL_HANDLE, xrEnumerateReferenceSpaces(session, 0, &count, nullptr), "xrEnumerateReferenceSpaces");
  std::vector<XrReferenceSpaceType> types(count);
  xr_check(XR_NULL_HANDLE, xrEnumerateReferenceSpaces(session, count, &count, types.data()),
           "xrEnumerateReferenceSpaces");
  XrReferenceSpaceCreateInfo info{};
  info.type = XR_TYPE_REFERENCE_SPACE_CREATE_INFO;
  info.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_LOCAL;
  for (XrReferenceSpaceType t : types)
    if (t == XR_REFERENCE_SPACE_TYPE_STAGE) info.referenceSpaceType = t;
  info.poseInReferenceSpace.orientation.w = 1;
  XrSpace space = XR_NULL_HANDLE;
  xr_check(XR_NULL_HANDLE, xrCreateReferenceSpace(session, &info, &space), "xrCreateReferenceSpace");
  spdlog::info("OpenXR reference space: {}",
               info.referenceSpaceType == XR_REFERENCE_SPACE_TYPE_STAGE ? "STAGE" : "LOCAL");
  return XrSpaceOwner(space);
}

// The runtime's first blend mode (its preferred): additive on optical see-through headsets.
XrEnvironmentBlendMode blend_mode(const XrSystem& xr) {
  std::uint32_t count = 0;
  xr_check(xr.instance.get(),
           xrEnumerateEnvironmentBlendModes(xr.instance.get(), xr.system, kStereo, 0, &count, nullptr),
           "xrEnumerateEnvironmentBlendModes");
  std::vector<XrEnvironmentBlendMode> modes(count);
  xr_check(xr.instance.get(),
           xrEnumerateEnvironmentBlendModes(xr.instance.get(), xr.system, kStereo, count, &count, modes.data()),
           "xrEnumerateEnvironmentBlendModes");
  return modes.empty() ? XR_ENVIRONMENT_BLEND_MODE_OPAQUE : modes.front();
}

// Copies the eye's rendered target into the swapchain's next image.
void present_eye(EyeSwapchain& eye, ImageCopier& copier) {
  std::uint32_t index = 0;
  XrSwapchainImageAcquireInfo acquire{XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO, nullptr};
  xr_check(XR_NULL_HANDLE, xrAcquireSwapchainImage(eye.swapchain.get(), &acquire, &index), "xrAcquireSwapchainImage");
  XrSwapchainImageWaitInfo wait{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO, nullptr, XR_INFINITE_DURATION};
  xr_check(XR_NULL_HANDLE, xrWaitSwapchainImage(eye.swapchain.get(), &wait), "xrWaitSwapchainImage");
  // The runtime expects the image back as a colour attachment.
  copier.copy(eye.target->colour_image(), eye.target->extent(), eye.images[index].image, eye.extent,
              VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, eye.copy);
  XrSwapchainImageReleaseInfo release{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO, nullptr};
  xr_check(XR_NULL_HANDLE, xrReleaseSwapchainImage(eye.swapchain.get(), &release), "xrReleaseSwapchainImage");
}

// The session's lifecycle from the runtime's events: begun when READY, ended
// when STOPPING, over when EXITING or LOSS_PENDING (or the instance is lost).
struct SessionState {
  bool running = false, over = false;
};

void handle_events(const XrSystem& xr, XrSession session, SessionState& state) {
  const XrInstance instance = xr.instance.get();
  for (;;) {
    XrEventDataBuffer event{XR_TYPE_EVENT_DATA_BUFFER, nullptr, {}};
    const XrResult polled = xrPollEvent(instance, &event);
    if (polled == XR_EVENT_UNAVAILABLE) return;
    xr_check(instance, polled, "xrPollEvent");
    if (event.type == XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING)
      throw XrFailure("--xr: the OpenXR runtime is going away (instance loss pending)");
    if (event.type != XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED) continue;
    const auto& changed = *reinterpret_cast<const XrEventDataSessionStateChanged*>(&event);
    switch (changed.state) {
      case XR_SESSION_STATE_READY: {
        XrSessionBeginInfo begin{XR_TYPE_SESSION_BEGIN_INFO, nullptr, kStereo};
        xr_check(instance, xrBeginSession(session, &begin), "xrBeginSession");
        state.running = true;
        spdlog::info("OpenXR session running");
        break;
      }
      case XR_SESSION_STATE_STOPPING:
        xr_check(instance, xrEndSession(session), "xrEndSession");
        state.running = false;
        break;
      case XR_SESSION_STATE_EXITING:
      case XR_SESSION_STATE_LOSS_PENDING: state.over = true; break;
      default: break;
    }
  }
}

}  // namespace

int run_xr(const ViewOptions& options, const ViewSetup& setup) {
  auto xr = open_xr_system();
  if (!xr) return program::report(xr.error());
  auto context = create_vulkan_for(*xr);
  if (!context) return program::report(context.error());
  spdlog::info("Vulkan device (from the OpenXR runtime): {}", context->device_name());
  auto opened = open_lung_source(options, setup);
  if (!opened) return program::report(opened.error());
  LungSource& lung = **opened;
  const XrInstance instance = xr->instance.get();
  try {
    XrGraphicsBindingVulkan2KHR binding{};
    binding.type = XR_TYPE_GRAPHICS_BINDING_VULKAN2_KHR;
    binding.instance = context->instance();
    binding.physicalDevice = context->physical_device();
    binding.device = context->device();
    binding.queueFamilyIndex = context->queue_family();
    binding.queueIndex = 0;
    XrSessionCreateInfo session_info{XR_TYPE_SESSION_CREATE_INFO, &binding, 0, xr->system};
    XrSession created = XR_NULL_HANDLE;
    xr_check(instance, xrCreateSession(instance, &session_info, &created), "xrCreateSession");
    const XrSessionOwner session(created);
    const XrSpaceOwner space = reference_space(session.get());
    const XrEnvironmentBlendMode blend = blend_mode(*xr);

    std::uint32_t view_count = 0;
    xr_check(instance, xrEnumerateViewConfigurationViews(instance, xr->system, kStereo, 0, &view_count, nullptr),
             "xrEnumerateViewConfigurationViews");
    std::vector<XrViewConfigurationView> config(view_count,
                                                {XR_TYPE_VIEW_CONFIGURATION_VIEW, nullptr, 0, 0, 0, 0, 0, 0});
    xr_check(instance,
             xrEnumerateViewConfigurationViews(instance, xr->system, kStereo, view_count, &view_count, config.data()),
             "xrEnumerateViewConfigurationViews");
    Renderer renderer(*context, options.alpha < 1);
    ImageCopier copier(*context);
    MeshBuffers buffers(*context, options.marker_mm);
    const std::int64_t format = swapchain_format(session.get());
    std::vector<EyeSwapchain> eyes;
    for (const XrViewConfigurationView& v : config)
      eyes.push_back(create_eye(session.get(), v, format, *context, renderer));

    FrameStats stats;
    SessionState state;
    bool exit_requested = false;
    int seq = 0;
    std::vector<XrView> views(eyes.size(), {XR_TYPE_VIEW, nullptr, {}, {}});
    std::vector<XrCompositionLayerProjectionView> projected(eyes.size());
    while (!state.over) {
      handle_events(*xr, session.get(), state);
      if (!state.running) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));  // the runtime has not made us visible yet
        continue;
      }
      if (options.frames != 0 && seq >= options.frames && !exit_requested) {
        xr_check(instance, xrRequestExitSession(session.get()), "xrRequestExitSession");
        exit_requested = true;
      }
      XrFrameWaitInfo wait{XR_TYPE_FRAME_WAIT_INFO, nullptr};
      XrFrameState frame{XR_TYPE_FRAME_STATE, nullptr, 0, 0, XR_FALSE};
      xr_check(instance, xrWaitFrame(session.get(), &wait, &frame), "xrWaitFrame");
      XrFrameBeginInfo begin{XR_TYPE_FRAME_BEGIN_INFO, nullptr};
      xr_check(instance, xrBeginFrame(session.get(), &begin), "xrBeginFrame");
      XrViewState view_state{XR_TYPE_VIEW_STATE, nullptr, 0};
      XrViewLocateInfo locate{XR_TYPE_VIEW_LOCATE_INFO, nullptr, kStereo, frame.predictedDisplayTime, space.get()};
      std::uint32_t located = 0;
      const bool render = frame.shouldRender && !exit_requested &&
                          XR_SUCCEEDED(xrLocateViews(session.get(), &locate, &view_state, std::uint32_t(views.size()),
                                                     &located, views.data())) &&
                          located == eyes.size() && (view_state.viewStateFlags & XR_VIEW_STATE_ORIENTATION_VALID_BIT) &&
                          (view_state.viewStateFlags & XR_VIEW_STATE_POSITION_VALID_BIT);
      XrCompositionLayerProjection layer{XR_TYPE_COMPOSITION_LAYER_PROJECTION, nullptr, 0, space.get(),
                                         std::uint32_t(eyes.size()), projected.data()};
      if (render) {
        auto depicted =
            sample_frame(lung, seq, buffers, stats, realtime_ns_of(*xr, frame.predictedDisplayTime));
        if (!depicted) return program::report(depicted.error());
        for (std::size_t i = 0; i < eyes.size(); ++i) {
          const auto render_start = std::chrono::steady_clock::now();
          renderer.render(*eyes[i].target, buffers,
                          view_constants(eye_from_pose(views[i].pose), setup.world_from_model, fov_of(views[i].fov),
                                         setup.colour, options, depicted->phase),
                          [&] { count_submission(lung, *depicted, stats); });
          stats.add_render_ms(ms_since(render_start));
          present_eye(eyes[i], copier);
          projected[i] = {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW, nullptr, views[i].pose, views[i].fov,
                          {eyes[i].swapchain.get(), {{0, 0}, {std::int32_t(eyes[i].extent.width),
                                                              std::int32_t(eyes[i].extent.height)}}, 0}};
        }
        stats.add_frame();
        ++seq;
      }
      const XrCompositionLayerBaseHeader* layers[] = {reinterpret_cast<const XrCompositionLayerBaseHeader*>(&layer)};
      XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO, nullptr, frame.predictedDisplayTime, blend, render ? 1u : 0u, layers};
      xr_check(instance, xrEndFrame(session.get(), &end), "xrEndFrame");
    }
    spdlog::info("showed {} frames on the headset", stats.frames());
    if (!options.stats_json.empty())
      if (auto written = write_stats(options.stats_json, stats, context->device_name()); !written)
        return program::report(written.error());
    return program::kExitOk;
  } catch (const XrFailure& failure) {
    spdlog::error("{}", failure.what());
    return program::kExitFailure;
  }
}

}  // namespace lungstream::viewer
