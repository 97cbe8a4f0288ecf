// lungstream-server --fiducials and lungstream-client --register-fiducials
// over real Cyclone DDS (loopback profile, domain 161): the client registers
// the stream's fiducials to world ones at start, reports it, and records
// world-space frames; a world file that does not match is one error line.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lungstream/sdk/registration.h"
#include "process.h"
#include "process_test_files.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::Process;

constexpr const char* kDomain = "161";

// Where a tracker saw the skin markers (kModel): 1 m in front, turned 90 degrees about z.
sdk::RigidTransform world_of_model() {
  sdk::RigidTransform t;
  t.rotation = {{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
  t.translation_mm = {0, 0, 1000};
  return t;
}

// Mean of the vertices of a binary PLY the client recorded.
std::array<double, 3> ply_mean(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t vertices = 0;
  while (std::getline(in, line) && line != "end_header")
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
  std::vector<float> xyz(3 * vertices);
  in.read(reinterpret_cast<char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * sizeof(float)));
  std::array<double, 3> mean{0, 0, 0};
  for (std::size_t i = 0; i < xyz.size(); ++i) mean[i % 3] += static_cast<double>(xyz[i]) / static_cast<double>(vertices);
  return mean;
}

TEST(WorldRegistration, ClientRegistersTheServersFiducialsAndRecordsWorldFrames) {
  setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
  const auto dir = out_dir("WorldRegistration");
  write_text(dir / "model.csv", fiducials_csv(kModel, {}));
  write_text(dir / "world.csv", fiducials_csv(kModel, world_of_model()));
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain", kDomain,
                                   "--stream-id", "registered", "--fiducials", (dir / "model.csv").string()},
                                  (dir / "server.log").string());
  const std::string stats = (dir / "client.json").string();
  Process client = Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", kDomain, "--stream-id", "registered",
                                   "--duration-s", "4", "--register-fiducials", (dir / "world.csv").string(),
                                   "--record", (dir / "frames").string(), "--record-every-s", "1",
                                   "--stats-json", stats},
                                  (dir / "client.log").string());
  EXPECT_EQ(client.wait(60s), std::optional<int>(0)) << testing::read_file((dir / "client.log").string());
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), std::optional<int>(0)) << testing::read_file((dir / "server.log").string());
  EXPECT_NE(testing::read_file((dir / "server.log").string()).find("5 fiducials"), std::string::npos);

  const auto j = nlohmann::json::parse(testing::read_file(stats));
  ASSERT_TRUE(j["registration"].is_object()) << j.dump();
  EXPECT_EQ(j["registration"]["fiducials_used"], 5);
  EXPECT_LT(j["registration"]["fre_mm"].get<double>(), 1e-3);  // the CSV keeps six decimals
  EXPECT_TRUE(j["registration"]["outliers"].empty());

  // The built-in lung's centroid is near the model origin; recorded frames
  // lie about it moved into the world, a metre up.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "frames")) {
    ++files;
    const auto mean = ply_mean(entry.path());
    EXPECT_GT(mean[2], 800.0) << entry.path();
    EXPECT_LT(std::abs(mean[2] - 1000.0), 200.0) << entry.path();
  }
  EXPECT_GE(files, 1u);
}

TEST(WorldRegistration, AWorldFileThatDoesNotMatchTheStreamIsOneErrorLine) {
  setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
  const auto dir = out_dir("WorldRegistrationMismatch");
  write_text(dir / "model.csv", fiducials_csv(kModel, {}));
  write_text(dir / "world.csv", "name,x_mm,y_mm,z_mm\nsternum,1,2,3\nleft,4,5,6\nelbow,7,8,10\n");
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain", kDomain,
                                   "--stream-id", "mismatch", "--fiducials", (dir / "model.csv").string()},
                                  (dir / "server.log").string());
  Process client = Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", kDomain, "--stream-id", "mismatch",
                                   "--duration-s", "30", "--register-fiducials", (dir / "world.csv").string()},
                                  (dir / "client.log").string());
  EXPECT_EQ(client.wait(60s), std::optional<int>(2));
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), std::optional<int>(0));
  const std::string log = testing::read_file((dir / "client.log").string());
  EXPECT_NE(log.find("lungstream-client: error: --register-fiducials"), std::string::npos) << log;
  EXPECT_NE(log.find("'elbow' is not among the model's 5"), std::string::npos) << log;
}

TEST(WorldRegistration, TheServerRefusesAFiducialFileFarFromTheMesh) {
  const auto dir = out_dir("WorldRegistrationFar");
  write_text(dir / "far.csv", "name,x_mm,y_mm,z_mm\na,0,0,0\nb,10,0,0\nc,0,0,5000\n");
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain", kDomain,
                                   "--fiducials", (dir / "far.csv").string()},
                                  (dir / "server.log").string());
  EXPECT_EQ(server.wait(60s), std::optional<int>(2));
  EXPECT_NE(testing::read_file((dir / "server.log").string()).find("'c' is "), std::string::npos);
}

}  // namespace
}  // namespace lungstream
