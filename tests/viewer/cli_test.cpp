// lungstream-view's refusals: each a single error line and an exit code,
// nothing written; --xr without an OpenXR runtime.
#include <gtest/gtest.h>

#include <algorithm>

#include "test_files.h"
#include "viewer_run.h"

namespace lungstream::viewer::testing {
namespace {

using mesh::testing::TempDir;

void expect_one_line_error(const ProgramRun& r, int code, const std::string& needle) {
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("lungstream-view: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST(ViewerCli, XrWithoutARuntimeIsOneLineAndExitOne) {
  TempDir dir;
  expect_one_line_error(run_viewer(dir.path(), "--xr --mesh builtin:2000"), 1, "no OpenXR runtime");
}

TEST(ViewerCli, BadCameraNumbersAreOneLineErrors) {
  TempDir dir;
  const std::string out = " --mesh builtin:2000 --offscreen --out '" + (dir / "out").string() + "'";
  expect_one_line_error(run_viewer(dir.path(), "--view-matrix=1,0,0,0,0,1,0,0,0,0,1,0,0,0,0" + out), 2, "expected 16");
  expect_one_line_error(run_viewer(dir.path(), "--view-matrix=1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,x" + out), 2, "'x' is not");
  expect_one_line_error(run_viewer(dir.path(), "--view-matrix=1,0,0,0,0,1,0,0,0,0,1,0,0,0,1,1" + out), 2, "last row");
  expect_one_line_error(run_viewer(dir.path(), "--fov-deg=30,-30,30,-30" + out), 2, "--fov-deg");
  expect_one_line_error(run_viewer(dir.path(), "--fov-deg=-30,30,95,-30" + out), 2, "--fov-deg");
  expect_one_line_error(run_viewer(dir.path(), "--fov-deg=-30,30,30,nan" + out), 2, "'nan' is not");
  expect_one_line_error(run_viewer(dir.path(), "--near-mm 0" + out), 2, "--near-mm");
  expect_one_line_error(run_viewer(dir.path(), "--eye middle" + out), 2, "--eye");
  expect_one_line_error(run_viewer(dir.path(), "--colour plaid" + out), 2, "--colour");
  expect_one_line_error(run_viewer(dir.path(), "--resize-at 2:240x150" + out), 2, "are for --window");
  const std::string window = " --mesh builtin:2000 --window";
  expect_one_line_error(run_viewer(dir.path(), "--resize-at 2:240" + window), 2, "is not FRAME:WxH");
  expect_one_line_error(run_viewer(dir.path(), "--resize-at x:240x150" + window), 2, "is not FRAME:WxH");
  expect_one_line_error(run_viewer(dir.path(), "--resize-at 0:240x150" + window), 2, "FRAME must be 1 or more");
  expect_one_line_error(run_viewer(dir.path(), "--resize-at 2:8x150" + window), 2, "16 to 8192");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

// --registration and --fiducials are files from elsewhere: each flaw is one
// line naming the file, and nothing is drawn.
TEST(ViewerCli, BadRegistrationOrFiducialFilesAreOneLineErrors) {
  TempDir dir;
  const std::string out = " --mesh builtin:2000 --offscreen --out '" + (dir / "out").string() + "'";
  const auto file = [&](const std::string& name, const std::string& text) {
    mesh::testing::write_bytes(dir / name, text);
    return "'" + (dir / name).string() + "'";
  };
  expect_one_line_error(run_viewer(dir.path(), "--registration '" + (dir / "none.json").string() + "'" + out), 1,
                        "none.json: cannot read");
  expect_one_line_error(run_viewer(dir.path(), "--registration " + file("text.json", "rotation") + out), 2,
                        "text.json: not a JSON object");
  expect_one_line_error(
      run_viewer(dir.path(), "--registration " +
                                 file("mirror.json", R"({"rotation": [[-1,0,0],[0,1,0],[0,0,1]], "translation_mm": [0,0,0]})") +
                                 out),
      2, "not a proper rotation");
  expect_one_line_error(
      run_viewer(dir.path(), "--registration " +
                                 file("short.json", R"({"rotation": [[1,0,0],[0,1,0]], "translation_mm": [0,0,0]})") + out),
      2, "short.json: needs rotation");
  expect_one_line_error(run_viewer(dir.path(), "--fiducials " + file("bad.csv", "name,x_mm,y_mm,z_mm\na,1,2\n") + out),
                        2, "bad.csv");
  expect_one_line_error(run_viewer(dir.path(), "--fiducials " + file("ok.csv", "name,x_mm,y_mm,z_mm\na,1,2,3\n") +
                                                   " --stream-id s --offscreen --out '" + (dir / "out").string() + "'"),
                        2, "--fiducials needs --mesh");
  expect_one_line_error(run_viewer(dir.path(), "--marker-mm 0" + out), 2, "--marker-mm");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(ViewerCli, AnUnreadableOrBrokenMeshIsOneLineError) {
  TempDir dir;
  const std::string out = " --offscreen --out '" + (dir / "out").string() + "'";
  expect_one_line_error(run_viewer(dir.path(), "--mesh '" + (dir / "missing.obj").string() + "'" + out), 1, "missing.obj");
  mesh::testing::write_bytes(dir / "broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  expect_one_line_error(run_viewer(dir.path(), "--mesh '" + (dir / "broken.obj").string() + "'" + out), 2, "broken.obj");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace lungstream::viewer::testing
