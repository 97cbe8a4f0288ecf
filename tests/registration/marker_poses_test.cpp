// lungstream-client --marker-poses with --register-fiducials against a real
// lungstream-server over loopback DDS (domain 197): a marker that moves 50 mm
// and turns 10 degrees moves every displayed frame by what its poses say;
// bad pose files are one error line and exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lungstream/sdk/registration.h"
#include "process.h"
#include "process_test_files.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::Process;

constexpr const char* kDomain = "197";
constexpr double kPi = 3.14159265358979323846;
constexpr double kRunS = 3.0;  // the marker's motion, from 0 to the last pose

sdk::RigidTransform about_z(double deg, sdk::Point3 translation_mm) {
  const double a = deg * kPi / 180;
  sdk::RigidTransform t;
  t.rotation = {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}};
  t.translation_mm = translation_mm;
  return t;
}

// The registration when the marker is first seen: the lung a metre in front.
const sdk::RigidTransform kRegistration = about_z(90, {0, 0, 1000});

// The marker at s seconds: turning 10 degrees and moving 50 mm along x over the run.
sdk::RigidTransform marker_at(double s) {
  const double f = std::clamp(s / kRunS, 0.0, 1.0);
  return about_z(10 * f, {300 + 50 * f, -20, 900});
}

std::string poses_csv() {
  std::ostringstream text;
  text.precision(12);
  text << "time_s,qw,qx,qy,qz,x_mm,y_mm,z_mm\n";
  for (int k = 0; k <= 30; ++k) {
    const double s = kRunS * k / 30;
    const double half = 0.5 * (10 * s / kRunS) * kPi / 180;
    const sdk::Point3 t = marker_at(s).translation_mm;
    text << s << ',' << std::cos(half) << ",0,0," << std::sin(half) << ',' << t[0] << ',' << t[1] << ',' << t[2]
         << '\n';
  }
  return text.str();
}

std::vector<std::vector<double>> world_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "display_time_ns,depicts_time_ns,volume_ml,mode,frames_behind,pose_time_s,model_centroid_x_mm,"
            "model_centroid_y_mm,model_centroid_z_mm,world_centroid_x_mm,world_centroid_y_mm,world_centroid_z_mm");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string field; std::getline(fields, field, ',');) f.push_back(field);
    if (f.size() != 12) continue;  // the model sample missed (a frame of another size): no centroids
    std::vector<double>& row = rows.emplace_back();
    for (std::size_t i = 5; i < 12; ++i) row.push_back(std::stod(f[i]));
  }
  return rows;
}

TEST(MarkerPoses, TheDisplayedLungMovesWithTheMarker) {
  setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
  const auto dir = out_dir("MarkerPoses");
  write_text(dir / "model.csv", fiducials_csv(kModel, {}));
  write_text(dir / "world.csv", fiducials_csv(kModel, kRegistration));
  write_text(dir / "poses.csv", poses_csv());
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain", kDomain,
                                   "--stream-id", "moving", "--fiducials", (dir / "model.csv").string()},
                                  (dir / "server.log").string());
  const std::string trace = (dir / "shown.csv").string();
  Process client = Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", kDomain, "--stream-id", "moving",
                                   "--duration-s", "5", "--register-fiducials", (dir / "world.csv").string(),
                                   "--marker-poses", (dir / "poses.csv").string(), "--present-hz", "30",
                                   "--present-trace", trace},
                                  (dir / "client.log").string());
  EXPECT_EQ(client.wait(60s), std::optional<int>(0)) << testing::read_file((dir / "client.log").string());
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), std::optional<int>(0)) << testing::read_file((dir / "server.log").string());

  const auto rows = world_rows(trace);
  ASSERT_GE(rows.size(), 20u) << testing::read_file((dir / "client.log").string());
  double first_s = 1e9, last_s = 0, largest_error_mm = 0;
  for (const auto& r : rows) {
    // marker(s) * marker(0)^-1 * registration, at the row's pose time.
    const sdk::RigidTransform expected = marker_at(r[0]).compose(marker_at(0).inverse()).compose(kRegistration);
    const sdk::Point3 want = expected.apply({r[1], r[2], r[3]});
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_NEAR(r[4 + a], want[a], 0.5) << "at " << r[0] << " s, axis " << a;
      largest_error_mm = std::max(largest_error_mm, std::abs(r[4 + a] - want[a]));
    }
    first_s = std::min(first_s, r[0]);
    last_s = std::max(last_s, r[0]);
  }
  std::printf("%zu displayed frames, largest world centroid error %.2g mm\n", rows.size(), largest_error_mm);
  // The run covers the motion: displayed before the marker moved far, and after it stopped.
  EXPECT_LT(first_s, 2.0);
  EXPECT_GT(last_s, kRunS);
}

// The client's one error line for a pose file, and its exit code.
void expect_refused(const std::string& name, const std::string& text, const std::string& says) {
  const auto dir = out_dir("MarkerPosesBad" + name);
  write_text(dir / "world.csv", fiducials_csv(kModel, kRegistration));
  write_text(dir / "poses.csv", text);
  Process client = Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", kDomain, "--stream-id", "none",
                                   "--duration-s", "30", "--register-fiducials", (dir / "world.csv").string(),
                                   "--marker-poses", (dir / "poses.csv").string()},
                                  (dir / "client.log").string());
  EXPECT_EQ(client.wait(30s), std::optional<int>(2)) << name;
  const std::string log = testing::read_file((dir / "client.log").string());
  EXPECT_NE(log.find("lungstream-client: error: --marker-poses"), std::string::npos) << log;
  EXPECT_NE(log.find(says), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
}

TEST(MarkerPoses, ABadPoseFileIsOneErrorLine) {
  const std::string header = "time_s,qw,qx,qy,qz,x_mm,y_mm,z_mm\n";
  expect_refused("Header", "t,qw,qx,qy,qz,x,y,z\n0,1,0,0,0,0,0,0\n", "poses.csv:1: the header must be");
  expect_refused("Fields", header + "0,1,0,0,0,0,0\n", "poses.csv:2: 7 fields, 8 needed");
  expect_refused("Number", header + "0,1,0,0,0,0,0,x\n", "poses.csv:2: field 8 'x' is not a number");
  expect_refused("Infinite", header + "0,1,0,0,0,inf,0,0\n", "field 6 is not finite");
  expect_refused("Order", header + "0,1,0,0,0,0,0,0\n1,1,0,0,0,0,0,0\n1,1,0,0,0,0,0,0\n",
                 "poses.csv:4: time_s is not after the previous row's");
  expect_refused("Quaternion", header + "0,0.5,0,0,0,0,0,0\n", "the quaternion's norm is 0.5");
  expect_refused("Empty", header, "no poses");
}

TEST(MarkerPoses, NeedsTheRegistrationItMoves) {
  const auto dir = out_dir("MarkerPosesAlone");
  write_text(dir / "poses.csv", poses_csv());
  Process client = Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", kDomain, "--duration-s", "30",
                                   "--marker-poses", (dir / "poses.csv").string()},
                                  (dir / "client.log").string());
  EXPECT_EQ(client.wait(30s), std::optional<int>(2));
  EXPECT_NE(testing::read_file((dir / "client.log").string()).find("--marker-poses needs --register-fiducials"),
            std::string::npos);
}

}  // namespace
}  // namespace lungstream
