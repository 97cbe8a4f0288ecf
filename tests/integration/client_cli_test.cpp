// lungstream-client as a user runs it: help, bad options, and a recording of
// a real stream that reads back as PLY.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "process.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::Process;

std::filesystem::path out_dir(const std::string& name) {
  const auto dir = std::filesystem::path(LUNGSTREAM_TEST_OUT) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

int run(const std::vector<std::string>& argv, const std::string& log) {
  Process p = Process::spawn(argv, log);
  return p.wait(60s).value_or(-1);
}

TEST(ClientProgram, HelpAndBadOptions) {
  const auto dir = out_dir("ClientProgramHelp");
  const std::string log = (dir / "out.log").string();
  EXPECT_EQ(run({LUNGSTREAM_CLIENT_BIN, "--help"}, log), 0);
  EXPECT_NE(testing::read_file(log).find("--stats-json"), std::string::npos);
  for (const char* flag : {"--frame-delivery", "best-effort", "--frame-history"})
    EXPECT_NE(testing::read_file(log).find(flag), std::string::npos) << flag;
  EXPECT_EQ(run({LUNGSTREAM_CLIENT_BIN, "--domain", "999"}, log), 2);
  EXPECT_NE(testing::read_file(log).find("lungstream-client: error:"), std::string::npos);
  EXPECT_EQ(run({LUNGSTREAM_CLIENT_BIN, "--duration-s", "-1"}, log), 2);
  for (const std::vector<std::string>& qos :
       {std::vector<std::string>{"--frame-delivery", "unreliable"},
        {"--frame-history", "0"},
        {"--frame-history", "129"},
        {"--frame-history", "deep"}}) {
    EXPECT_EQ(run({LUNGSTREAM_CLIENT_BIN, qos[0], qos[1], "--duration-s", "1"}, log), 2) << qos[1];
    const std::string out = testing::read_file(log);
    EXPECT_NE(out.find("lungstream-client: error: " + qos[0]), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  }
  EXPECT_EQ(run({LUNGSTREAM_CLIENT_BIN, "--record", "/proc/no/such/dir", "--duration-s", "1"}, log), 1);
  EXPECT_NE(testing::read_file(log).find("cannot create /proc/no/such/dir"), std::string::npos);
}

TEST(ClientProgram, RecordsFramesThatReadBackAsPly) {
  setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
  const auto dir = out_dir("ClientProgramRecords");
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain",
                                   "221", "--stream-id", "rec"},
                                  (dir / "server.log").string());
  const std::string stats = (dir / "client.json").string();
  EXPECT_EQ(run({LUNGSTREAM_CLIENT_BIN, "--domain", "221", "--duration-s", "4", "--record",
                 (dir / "frames").string(), "--record-every-s", "1", "--stats-json", stats},
                (dir / "client.log").string()),
            0)
      << testing::read_file((dir / "client.log").string());
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), std::optional<int>(0));
  const auto j = nlohmann::json::parse(testing::read_file(stats));
  const std::uint32_t vertices = j["vertices"];
  ASSERT_GT(vertices, 0u);
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "frames")) {
    ++files;
    std::ifstream in(entry.path(), std::ios::binary);
    std::string line, header;
    std::size_t declared = 0, faces = 0;
    while (std::getline(in, line) && line != "end_header") {
      if (line.rfind("element vertex ", 0) == 0) declared = std::stoul(line.substr(15));
      if (line.rfind("element face ", 0) == 0) faces = std::stoul(line.substr(13));
    }
    EXPECT_EQ(declared, vertices) << entry.path();
    const auto body = std::filesystem::file_size(entry.path()) - static_cast<std::size_t>(in.tellg());
    EXPECT_EQ(body, 12 * declared + 13 * faces) << entry.path();
    std::vector<float> xyz(3 * declared);
    in.read(reinterpret_cast<char*>(xyz.data()), static_cast<std::streamsize>(12 * declared));
    for (float v : xyz) ASSERT_TRUE(std::isfinite(v) && std::abs(v) < 1000) << entry.path();
  }
  EXPECT_GE(files, 2u);
}

// A best-effort reader matches the server's reliable frame writer: DDS
// lets the reader ask for less than the writer offers.
TEST(ClientProgram, ABestEffortClientVerifiesTheFramesOfAReliableServer) {
  setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
  const auto dir = out_dir("ClientProgramBestEffort");
  const std::string server_log = (dir / "server.log").string();
  Process server = Process::spawn({LUNGSTREAM_SERVER_BIN, "--mesh", "builtin:4000", "--domain",
                                   "198", "--stream-id", "be", "--frame-history", "8"},
                                  server_log);
  const std::string stats = (dir / "client.json").string();
  const std::string client_log = (dir / "client.log").string();
  EXPECT_EQ(run({LUNGSTREAM_CLIENT_BIN, "--domain", "198", "--duration-s", "3", "--frame-delivery",
                 "best-effort", "--frame-history", "2", "--stats-json", stats},
                client_log),
            0)
      << testing::read_file(client_log);
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), std::optional<int>(0));
  EXPECT_NE(testing::read_file(server_log).find("lungstream/v1/frame (reliable, history 8)"),
            std::string::npos)
      << testing::read_file(server_log);
  EXPECT_NE(testing::read_file(client_log).find("predicted frames best-effort, history 2"),
            std::string::npos)
      << testing::read_file(client_log);
  const auto j = nlohmann::json::parse(testing::read_file(stats));
  EXPECT_EQ(j["frame_qos"]["delivery"], "best-effort");
  EXPECT_EQ(j["frame_qos"]["history"], 2);
  EXPECT_EQ(j["checksum_failures"], 0);
  // At 60 Hz with a keyframe a second, all but a few verified frames are
  // predicted ones, which only the frame topic carries.
  EXPECT_GT(j["frames_verified"].get<int>(), 60) << j.dump();
  EXPECT_GT(j["frames_verified"].get<int>(), 4 * j["frames_received"].get<int>() / 5) << j.dump();
}

}  // namespace
}  // namespace lungstream
