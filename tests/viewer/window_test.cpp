// lungstream-view --window under Xvfb (xvfb-run): the image read back from
// the window's swapchain shows the lung where the offscreen mask says it is;
// without a display the window is one error line.
#include <gtest/gtest.h>

#include <algorithm>

#include "test_files.h"
#include "viewer_run.h"

namespace lungstream::viewer::testing {
namespace {

using mesh::testing::TempDir;

// The pixels a window screenshot lights against those an offscreen mask covers.
struct Coverage {
  long lit = 0;
  double iou = 0;
};
Coverage compare(const Image& window, const Image& mask) {
  std::vector<std::uint8_t> lit(mask.pixels.size()), covered(mask.pixels.size());
  for (std::size_t i = 0; i < lit.size(); ++i) {
    const std::uint8_t* p = &window.pixels[4 * i];
    lit[i] = std::max({p[0], p[1], p[2]}) > 10;
    covered[i] = mask.pixels[i] > 127;
  }
  return {long(std::count(lit.begin(), lit.end(), 1)), intersection_over_union(lit, covered)};
}

TEST(ViewerWindow, UnderXvfbTheWindowShowsTheLung) {
  TempDir dir;
  const std::string shot = (dir / "window.png").string();
  const std::string camera = " --mesh builtin:5000 --width 160 --height 120 --colour phase";
  ProgramRun r = run_viewer(dir.path(), "--frames 3 --window --screenshot '" + shot + "'" + camera,
                            "xvfb-run -a -s '-screen 0 320x240x24' ");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_viewer(dir.path(), "-q --offscreen --mask --out '" + dir.path().string() + "'" + camera);
  ASSERT_EQ(r.code, 0) << r.err;
  const Image window = read_png(shot, 4);
  const Image mask = read_png(dir / "frame-0000-mono-mask.png", 1);
  ASSERT_EQ(window.width, 160);
  ASSERT_EQ(window.height, 120);
  const Coverage c = compare(window, mask);
  EXPECT_GT(c.lit, long(mask.pixels.size() / 10));
  EXPECT_GE(c.iou, 0.95);
}

// Resized by the program itself after a few frames (as a user dragging the
// border): a new swapchain, target and field of view at the new size, and the
// last frame shows the lung where the offscreen render at that size does.
TEST(ViewerWindow, AResizedWindowGetsANewSwapchainAndStillShowsTheLung) {
  TempDir dir;
  const std::string shot = (dir / "window.png").string();
  const std::string camera = " --mesh builtin:5000 --colour phase";
  ProgramRun r = run_viewer(dir.path(),
                            "--frames 5 --window --width 160 --height 120 --resize-at 2:240x150 --screenshot '" + shot +
                                "'" + camera,
                            "xvfb-run -a -s '-screen 0 320x240x24' ");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("frame 2: the window is 240x150: swapchain, target and field of view re-created"),
            std::string::npos)
      << r.err;
  r = run_viewer(dir.path(),
                 "-q --offscreen --mask --width 240 --height 150 --out '" + dir.path().string() + "'" + camera);
  ASSERT_EQ(r.code, 0) << r.err;
  const Image window = read_png(shot, 4);
  const Image mask = read_png(dir / "frame-0000-mono-mask.png", 1);
  ASSERT_EQ(window.width, 240);
  ASSERT_EQ(window.height, 150);
  EXPECT_GE(compare(window, mask).iou, 0.95);
}

TEST(ViewerWindow, WithoutADisplayIsOneLineError) {
  TempDir dir;
  const ProgramRun r = run_viewer(dir.path(), "--window --mesh builtin:2000", "env -u DISPLAY -u WAYLAND_DISPLAY ");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("is DISPLAY set"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lungstream::viewer::testing
