// --window: the lung in a desktop window through GLFW. Each frame is drawn by
// the offscreen renderer and copied into the window's swapchain; the mouse
// orbits the camera about the lung, C cycles the colour mode, E the eye.
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <numbers>
#include <string>

#include "frame_view.h"
#include "lungstream/program/program.h"
#include "modes.h"
#include "png_writer.h"
#include "registration_view.h"
#include "renderer.h"
#include "swapchain.h"

namespace lungstream::viewer {
namespace {

// GLFW reports errors through a callback; the last one names why it failed.
std::string& last_glfw_error() {
  static std::string message;
  return message;
}

class GlfwWindow {
 public:
  GlfwWindow(int width, int height) {
    glfwSetErrorCallback([](int, const char* description) { last_glfw_error() = description; });
    if (!glfwInit()) return;
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    window_ = glfwCreateWindow(width, height, "lungstream-view", nullptr, nullptr);
  }
  GlfwWindow(const GlfwWindow&) = delete;
  GlfwWindow& operator=(const GlfwWindow&) = delete;
  ~GlfwWindow() {
    if (window_ != nullptr) glfwDestroyWindow(window_);
    glfwTerminate();
  }
  GLFWwindow* get() const { return window_; }
  VkExtent2D framebuffer_extent() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return {std::uint32_t(std::max(w, 1)), std::uint32_t(std::max(h, 1))};
  }

 private:
  GLFWwindow* window_ = nullptr;
};

// A key that went down since the last frame.
class KeyPress {
 public:
  explicit KeyPress(int key) : key_(key) {}
  bool pressed(GLFWwindow* window) {
    const bool down = glfwGetKey(window, key_) == GLFW_PRESS;
    const bool edge = down && !was_down_;
    was_down_ = down;
    return edge;
  }

 private:
  int key_;
  bool was_down_ = false;
};

}  // namespace

int run_window(const ViewOptions& options, const ViewSetup& setup) {
  GlfwWindow window(options.width, options.height);
  if (window.get() == nullptr)
    return program::report(io_error("--window: no window (GLFW: " +
                                    (last_glfw_error().empty() ? std::string("unknown error") : last_glfw_error()) +
                                    "); is DISPLAY set?"));
  std::uint32_t count = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&count);
  if (names == nullptr) return program::report(Error{Error::Code::unsupported, "--window: Vulkan cannot present to a GLFW window here"});
  auto context = VulkanContext::create(std::vector<std::string>(names, names + count), {VK_KHR_SWAPCHAIN_EXTENSION_NAME});
  if (!context) return program::report(context.error());
  spdlog::info("Vulkan device: {}", context->device_name());
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  vk_check(glfwCreateWindowSurface(context->instance(), window.get(), nullptr, &surface), "glfwCreateWindowSurface");
  auto opened = open_lung_source(options, setup);
  if (!opened) {
    vkDestroySurfaceKHR(context->instance(), surface, nullptr);
    return program::report(opened.error());
  }
  LungSource& lung = **opened;

  int status = program::kExitOk;
  {
    Renderer renderer(*context, options.alpha < 1);
    MeshBuffers buffers(*context, options.marker_mm);
    std::unique_ptr<Swapchain> swapchain;
    std::unique_ptr<OffscreenTarget> target;
    FieldOfView fov = setup.fov;
    ColourMode colour = setup.colour;
    Eye eye = setup.eyes.front();
    KeyPress colour_key(GLFW_KEY_C), eye_key(GLFW_KEY_E);
    double yaw = 0, pitch = 0, last_x = 0, last_y = 0;
    bool dragging = false;
    std::vector<std::uint8_t> screenshot;
    VkExtent2D screenshot_extent{};
    FrameStats stats;
    for (int seq = 0; (options.frames == 0 || seq < options.frames) && !glfwWindowShouldClose(window.get()); ++seq) {
      if (setup.resize && seq == setup.resize->frame)
        glfwSetWindowSize(window.get(), setup.resize->width, setup.resize->height);
      glfwPollEvents();
      if (glfwGetKey(window.get(), GLFW_KEY_Q) == GLFW_PRESS || glfwGetKey(window.get(), GLFW_KEY_ESCAPE) == GLFW_PRESS)
        break;
      if (colour_key.pressed(window.get())) colour = next_colour_mode(colour);
      if (eye_key.pressed(window.get())) eye = eye == Eye::mono ? Eye::left : eye == Eye::left ? Eye::right : Eye::mono;
      double x = 0, y = 0;
      glfwGetCursorPos(window.get(), &x, &y);
      const bool down = glfwGetMouseButton(window.get(), GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
      if (down && dragging) {
        yaw += (x - last_x) * 0.01;
        pitch = std::clamp(pitch + (y - last_y) * 0.01, -1.4, 1.4);
      }
      dragging = down;
      last_x = x;
      last_y = y;

      const VkExtent2D size = window.framebuffer_extent();
      if (!swapchain || swapchain->extent().width != size.width || swapchain->extent().height != size.height) {
        // A resize: new swapchain, target and (unless given) field of view.
        vkDeviceWaitIdle(context->device());
        swapchain.reset();
        swapchain = std::make_unique<Swapchain>(*context, surface, size);
        target = std::make_unique<OffscreenTarget>(*context, renderer.render_pass(), swapchain->extent());
        if (options.fov_deg.empty()) fov = symmetric_fov(30, int(swapchain->extent().width), int(swapchain->extent().height));
        if (seq > 0)
          spdlog::info("frame {}: the window is {}x{}: swapchain, target and field of view re-created", seq,
                       swapchain->extent().width, swapchain->extent().height);
      }
      auto depicted = sample_frame(lung, seq, buffers, stats);
      if (!depicted) {
        status = program::report(depicted.error());
        break;
      }
      const Matrix4 head = setup.head_from_world.value_or(
          orbit_view(world_bounds(lung.bounds(), setup.world_from_model), fov, yaw, pitch));
      const auto render_start = std::chrono::steady_clock::now();
      renderer.render(*target, buffers,
                      view_constants(multiply(eye_from_head(eye, options.ipd_mm), head), setup.world_from_model, fov,
                                     colour, options, depicted->phase),
                      [&] { count_submission(lung, *depicted, stats); });
      stats.add_render_ms(ms_since(render_start));
      const bool last = options.frames != 0 && seq + 1 == options.frames;
      screenshot_extent = swapchain->extent();
      if (!swapchain->present(target->colour_image(), target->extent(),
                              last && !options.screenshot.empty() ? &screenshot : nullptr))
        swapchain.reset();  // re-created at the next frame's size
      stats.add_frame();
    }
    vkDeviceWaitIdle(context->device());
    if (status == program::kExitOk && !options.screenshot.empty()) {
      if (screenshot.empty()) {
        status = program::report(io_error(options.screenshot + ": no frame was presented (set --frames)"));
      } else if (auto s = write_png_rgba(options.screenshot, int(screenshot_extent.width),
                                         int(screenshot_extent.height), screenshot);
                 !s) {
        status = program::report(s.error());
      }
    }
    spdlog::info("showed {} frames", stats.frames());
    if (status == program::kExitOk && !options.stats_json.empty())
      if (auto written = write_stats(options.stats_json, stats, context->device_name()); !written)
        status = program::report(written.error());
  }
  vkDestroySurfaceKHR(context->instance(), surface, nullptr);
  return status;
}

}  // namespace lungstream::viewer
