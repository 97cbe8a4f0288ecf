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
  std::vector<std::uint8_t> lit(mask.pixels.size()), covered(mask.pixels.size());
  for (std::size_t i = 0; i < lit.size(); ++i) {
    const std::uint8_t* p = &window.pixels[4 * i];
    lit[i] = std::max({p[0], p[1], p[2]}) > 10;
    covered[i] = mask.pixels[i] > 127;
  }
  EXPECT_GT(std::count(lit.begin(), lit.end(), 1), long(lit.size() / 10));
  EXPECT_GE(intersection_over_union(lit, covered), 0.95);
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
