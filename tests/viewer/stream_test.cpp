// lungstream-view on a live stream: lungstream-server and the viewer as
// processes over loopback DDS (deploy/dds/loopback.xml), domains 190-191. The
// viewer samples the stream through the SDK each frame straight into its
// vertex buffers, coloured by the displacement from the lowest volume seen;
// a server restarted with another mesh makes it re-create its buffers and go
// on, drawing the new StreamInfo's fiducials.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "loopback_test.h"
#include "process.h"
#include "viewer_run.h"

namespace lungstream::viewer::testing {
namespace {

using namespace std::chrono_literals;
using lungstream::testing::Process;

const std::map<std::string, std::uint32_t> kDomains = {
    {"FollowsAStreamAcrossARestartWithAnotherMesh", 190},
    {"NoStreamIsOneLineErrorAfterTheWait", 191},
};

std::size_t rows_in(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines == 0 ? 0 : lines - 1;
}

// Waits (generously) until the viewer has written `rows` frames.
bool wait_for_rows(const std::filesystem::path& csv, std::size_t rows, Process& viewer) {
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < deadline && viewer.running()) {
    if (rows_in(csv) >= rows) return true;
    std::this_thread::sleep_for(50ms);
  }
  return rows_in(csv) >= rows;
}

std::size_t covered(const std::filesystem::path& mask_png) {
  const Image mask = read_png(mask_png, 1);
  std::size_t n = 0;
  for (std::uint8_t p : mask.pixels) n += p > 127;
  return n;
}

Process start_server(const lungstream::testing::LoopbackTest& t, const std::string& mesh, const std::string& log,
                     std::vector<std::string> more = {}) {
  std::vector<std::string> args = {LUNGSTREAM_SERVER_BIN, "--mesh", mesh, "--domain", std::to_string(t.domain),
                                   "--stream-id", "view", "--rate-hz", "30", "-q"};
  args.insert(args.end(), more.begin(), more.end());
  return Process::spawn(args, (t.out / log).string());
}

// Fiducials 20 mm in front of the lung (toward the camera), written for the server's --fiducials.
std::vector<std::array<double, 3>> fiducials_in_front(const mesh::Mesh& lung, const std::filesystem::path& csv) {
  const mesh::Bounds box = mesh::bounds(lung.positions);
  const double cx = (box.min[0] + box.max[0]) / 2, cz = (box.min[2] + box.max[2]) / 2;
  const std::vector<std::array<double, 3>> points = {
      {cx - 40, box.min[1] - 20, cz + 30}, {cx + 35, box.min[1] - 20, cz - 25}, {cx, box.min[1] - 20, cz - 60}};
  std::ofstream out(csv);
  out << "name,x_mm,y_mm,z_mm\n";
  for (std::size_t i = 0; i < points.size(); ++i)
    out << "f" << i << "," << points[i][0] << "," << points[i][1] << "," << points[i][2] << "\n";
  return points;
}

TEST(ViewerStream, FollowsAStreamAcrossARestartWithAnotherMesh) {
  auto t = lungstream::testing::start_loopback_test(LUNGSTREAM_LOOPBACK_PROFILE, LUNGSTREAM_TEST_OUT, kDomains);
  ASSERT_TRUE(t);
  std::optional<Process> server = start_server(*t, "builtin:4000", "server1.log");
  const auto out = t->out / "frames";
  // The restarted server's mesh, framed by a camera the test knows, so its
  // StreamInfo's fiducials can be found in the last frame.
  auto second = mesh::open_source("builtin:2000", {});
  ASSERT_TRUE(second.ok());
  const std::vector<std::array<double, 3>> fiducials = fiducials_in_front(second->mesh, t->out / "fiducials.csv");
  const Camera camera = square_camera(look_at_lung(second->mesh, 450, 0), 128, 25);
  Process viewer = Process::spawn(
      {LUNGSTREAM_VIEW_PROGRAM, "--stream-id", "view", "--domain", std::to_string(t->domain), "--offscreen", "--mask",
       "--out", out.string(), "--frames", "30", "--every-s", "0.3", "--width", "128", "--height", "128",
       "--fov-deg=-25,25,25,-25", "--view-matrix=" + matrix_flag(camera.eye_from_world), "--marker-mm", "8",
       "--colour", "displacement", "--wait-s", "30", "--stats-json", (t->out / "stats.json").string()},
      (t->out / "viewer.log").string());
  ASSERT_TRUE(wait_for_rows(out / "frames.csv", 3, viewer)) << lungstream::testing::read_file(viewer.log_path());
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait(30s), std::optional<int>(0));
  server = start_server(*t, "builtin:2000", "server2.log", {"--fiducials", (t->out / "fiducials.csv").string()});
  EXPECT_EQ(viewer.wait(120s), std::optional<int>(0)) << lungstream::testing::read_file(viewer.log_path());
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait(30s), std::optional<int>(0));

  const auto stats = nlohmann::json::parse(lungstream::testing::read_file((t->out / "stats.json").string()));
  EXPECT_EQ(stats["frames_rendered"], 30);
  EXPECT_EQ(stats["topology_changes"], 1) << stats.dump();
  EXPECT_TRUE(stats["depicts_to_submit_ms"].is_object()) << stats.dump();
  EXPECT_GT(covered(out / "frame-0000-mono-mask.png"), 128u * 128u / 10);
  EXPECT_GT(covered(out / "frame-0029-mono-mask.png"), 128u * 128u / 10);
  // The first frame sampled is the first rest shape: the lung is at rest
  // everywhere, among the markers of the mesh's landmarks.
  const auto first = lung_pixels(out, "frame-0000-mono");
  const auto at_rest = std::count_if(first.begin(), first.end(), is_viridis_zero);
  EXPECT_GT(at_rest, std::ptrdiff_t(first.size() / 2));
  EXPECT_EQ(at_rest + std::count_if(first.begin(), first.end(), is_marker_colour), std::ptrdiff_t(first.size()));
  const Image last = read_png(out / "frame-0029-mono.png", 4);
  for (const auto& f : fiducials) EXPECT_TRUE(is_marker(last, project(camera, f))) << f[0] << "," << f[1] << "," << f[2];
  EXPECT_NE(lungstream::testing::read_file(viewer.log_path()).find("buffers re-created"), std::string::npos);
}

TEST(ViewerStream, NoStreamIsOneLineErrorAfterTheWait) {
  auto t = lungstream::testing::start_loopback_test(LUNGSTREAM_LOOPBACK_PROFILE, LUNGSTREAM_TEST_OUT, kDomains);
  ASSERT_TRUE(t);
  const ProgramRun r = run_viewer(t->out, "--stream-id nobody --domain " + std::to_string(t->domain) +
                                              " --wait-s 1 --offscreen --out '" + (t->out / "frames").string() + "'");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("no verified frame within"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(t->out / "frames"));
}

}  // namespace
}  // namespace lungstream::viewer::testing
