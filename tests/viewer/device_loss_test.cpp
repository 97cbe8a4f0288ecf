// A lost Vulkan device is one error line and exit 1. lavapipe cannot be made
// to lose its device, so this drives the code every mode runs through in
// main() (run_reporting_device_loss) with the failure vk_check raises for
// VK_ERROR_DEVICE_LOST, as a submit, a fence wait or a present would see it.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <sstream>

#include "vulkan_context.h"
#include "vulkan_errors.h"

namespace lungstream::viewer {
namespace {

// The log of one test, captured as the program writes it ("level: message").
class CapturedLog {
 public:
  CapturedLog() : previous_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>("viewer", std::make_shared<spdlog::sinks::ostream_sink_mt>(text_));
    logger->set_pattern("%l: %v");
    spdlog::set_default_logger(logger);
  }
  ~CapturedLog() { spdlog::set_default_logger(previous_); }
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::shared_ptr<spdlog::logger> previous_;
};

TEST(ViewerDeviceLoss, ALostDeviceIsOneErrorLineAndExit1) {
  CapturedLog log;
  int frames_shown = 0;
  const int code = run_reporting_device_loss([&] {
    ++frames_shown;
    vk_check(VK_ERROR_DEVICE_LOST, "vkQueueSubmit");
    ++frames_shown;  // never reached: nothing runs on a lost device
    return 0;
  });
  EXPECT_EQ(code, 1);
  EXPECT_EQ(frames_shown, 1);
  const std::string text = log.text();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_EQ(text.rfind("error: the Vulkan device was lost (VK_ERROR_DEVICE_LOST from vkQueueSubmit)", 0), 0u) << text;
}

TEST(ViewerDeviceLoss, AModeThatEndsNormallyKeepsItsExitCode) {
  CapturedLog log;
  EXPECT_EQ(run_reporting_device_loss([] { return 2; }), 2);
  EXPECT_EQ(log.text(), "");
}

TEST(ViewerDeviceLoss, OtherVulkanFailuresAreNotTakenForALostDevice) {
  CapturedLog log;
  EXPECT_THROW(run_reporting_device_loss([] {
                 vk_check(VK_ERROR_OUT_OF_DEVICE_MEMORY, "vkAllocateMemory");
                 return 0;
               }),
               std::runtime_error);
  EXPECT_EQ(log.text(), "");
  EXPECT_NO_THROW(vk_check(VK_SUCCESS, "vkQueueSubmit"));
}

}  // namespace
}  // namespace lungstream::viewer
