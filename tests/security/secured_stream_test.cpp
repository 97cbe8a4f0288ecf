// A secured deployment end to end: lungstream-server and lungstream-client
// as processes with --security folders of the test PKI, over real Cyclone DDS
// on the loopback profile (domains 70-79), and a capture of the loopback
// traffic. The test process holds at most one secured participant per domain
// (Cyclone 0.10 gives later ones the first one's permissions).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "loopback_capture.h"
#include "lungstream/proto/dds.h"
#include "pki.h"
#include "process.h"
#include "stream_watch.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::Process;
using testing::test_pki;
using Json = nlohmann::json;

class SecuredStream : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
    out_ = std::filesystem::path(LUNGSTREAM_TEST_OUT) /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(out_);
    std::filesystem::create_directories(out_);
  }

  std::string path(const std::string& name) const { return (out_ / name).string(); }

  // A folder of the test PKI, or "" for none.
  static std::vector<std::string> security(const std::string& folder) {
    if (folder.empty()) return {};
    return {"--security", folder};
  }

  Process server(const std::string& folder, std::uint32_t domain) {
    std::vector<std::string> argv{LUNGSTREAM_SERVER_BIN, "--domain",     std::to_string(domain),
                                  "--stream-id",         "lung",         "--mesh",
                                  "builtin:10000",       "--stats-json", path("server.json")};
    for (const std::string& a : security(folder)) argv.push_back(a);
    return Process::spawn(argv, path("server.log"));
  }

  Process client(const std::string& name, const std::string& folder, double seconds) {
    std::vector<std::string> argv{LUNGSTREAM_CLIENT_BIN,
                                  "--domain",
                                  std::to_string(domain_),
                                  "--stream-id",
                                  "lung",
                                  "--duration-s",
                                  std::to_string(seconds),
                                  "--stats-json",
                                  path(name + ".json"),
                                  "--client-id",
                                  name};
    for (const std::string& a : security(folder)) argv.push_back(a);
    return Process::spawn(argv, path(name + ".log"));
  }

  // An in-process headset that has verified a frame: the server is up.
  std::unique_ptr<sdk::Client> watch(const std::string& folder) {
    sdk::ClientOptions o;
    o.domain = domain_;
    o.stream_id = "lung";
    o.client_id = "test-watcher";
    o.security_dir = folder;
    auto watcher = testing::watch_stream(o, 120s);
    if (!watcher) throw std::runtime_error(watcher.error().message);
    EXPECT_NE((*watcher)->latest(), nullptr) << testing::read_file(path("server.log"));
    return std::move(watcher).value();
  }

  Json json(const std::string& name) const {
    const std::string text = testing::read_file(path(name + ".json"));
    EXPECT_FALSE(text.empty()) << "no " << path(name + ".json");
    return text.empty() ? Json::object() : Json::parse(text);
  }

  static void expect_exit(Process& p, int code) {
    EXPECT_EQ(p.wait(60s), std::optional<int>(code)) << testing::read_file(p.log_path());
  }

  // The serialized StreamInfo of the stream on `domain`, read as a headset.
  static std::vector<std::uint8_t> stream_info(std::uint32_t domain, const std::string& folder) {
    auto participant = dds::Participant::create({domain, {}, folder}).value();
    auto reader = dds::Reader::create(participant, proto::kStreamTopic).value();
    std::vector<std::uint8_t> bytes;
    for (int i = 0; i < 2400 && bytes.empty(); ++i) {  // up to 120 s
      reader.take(
          [&](const dds::EnvelopeView& e) { bytes.assign(e.payload.begin(), e.payload.end()); });
      if (bytes.empty()) std::this_thread::sleep_for(50ms);
    }
    return bytes;
  }

  struct Capture {
    double payload_bytes = 0;  // UDP payload on the domain's ports
    std::size_t stream_info_size = 0;
    bool holds_stream_info = false;  // a distinctive window of it
  };

  // Captures the loopback traffic of domain's ports while a server streams,
  // and searches it for a distinctive window of the StreamInfo.
  Capture capture_stream(std::uint32_t domain, bool secured, const std::string& pcap) {
    bench::LoopbackCapture capture(domain, pcap, /*snap_bytes=*/0);
    Process s = server(secured ? test_pki().folder("server") : "", domain);
    const std::vector<std::uint8_t> info =
        stream_info(domain, secured ? test_pki().folder("headset-1") : "");
    s.signal(SIGTERM);
    EXPECT_EQ(s.wait(60s), std::optional<int>(0)) << testing::read_file(s.log_path());
    Capture result{capture.stop(), info.size(), false};
    EXPECT_GT(info.size(), 4096u) << "no StreamInfo read";
    if (info.size() <= 4096) return result;
    // 48 bytes of the topology, well inside the first DDS fragment.
    const auto window = info.begin() + 2048;
    const std::string packets = testing::read_file(pcap);
    const auto same = [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; };
    result.holds_stream_info =
        std::search(packets.begin(), packets.end(), window, window + 48, same) != packets.end();
    return result;
  }

  std::filesystem::path out_;
  // Each test sets its own (70-79), so a stray process of one never feeds another.
  // A secured server, seen streaming by `watcher` (a PKI folder), followed
  // for `seconds` by the headless client `name` with the PKI folder
  // `folder`; the server stopped. The client's --stats-json.
  Json follow_secured_stream(const std::string& name, const std::string& folder, const std::string& watcher,
                             double seconds) {
    Process s = server(test_pki().folder("server"), domain_);
    watch(test_pki().folder(watcher)).reset();
    Process headset = client(name, test_pki().folder(folder), seconds);
    expect_exit(headset, 0);
    s.signal(SIGTERM);
    expect_exit(s, 0);
    return json(name);
  }

  std::uint32_t domain_ = 0;
};

TEST_F(SecuredStream, APermittedHeadsetVerifiesTheSecuredStream) {
  domain_ = 70;
  const Json c = follow_secured_stream("headset", "headset-1", "headset-2", 4);
  EXPECT_GE(c["frames_verified"].get<double>(), 30) << c.dump();
  EXPECT_EQ(c["checksum_failures"], 0) << c.dump();
  EXPECT_EQ(c["vertices"], json("server")["vertices"]);
  // Both headsets took part: none is counted as refused.
  const Json security = json("server")["security"];
  EXPECT_EQ(security["participants_refused"], 0) << security.dump();
  EXPECT_GE(security["participants_authenticated"].get<double>(), 2) << security.dump();
}

TEST_F(SecuredStream, AHeadsetNotPermittedTheClockFollowsTheStreamWithoutIt) {
  domain_ = 76;
  const Json c = follow_secured_stream("no-clock", "headset-without-clock", "headset-1", 3);
  EXPECT_GE(c["frames_verified"].get<double>(), 30) << c.dump();
  EXPECT_EQ(c["clock"]["valid"], false) << c.dump();
  EXPECT_EQ(c["clock"]["exchanges"], 0) << c.dump();
  EXPECT_NE(testing::read_file(path("no-clock.log")).find("no clock estimate: the time topics cannot be created"),
            std::string::npos)
      << testing::read_file(path("no-clock.log"));
}

TEST_F(SecuredStream, ParticipantsWithoutAPermittedIdentityGetNoFrames) {
  domain_ = 71;
  Process s = server(test_pki().folder("server"), domain_);
  auto watcher = watch(test_pki().folder("headset-2"));
  Process permitted = client("permitted", test_pki().folder("headset-1"), 4);
  Process no_certificate = client("no-certificate", "", 4);
  Process other_ca = client("other-ca", test_pki().foreign_folder("headset-1"), 4);
  expect_exit(permitted, 0);
  expect_exit(no_certificate, 0);
  expect_exit(other_ca, 0);
  // An expired identity does not even join.
  Process expired = client("expired", test_pki().folder("headset-expired"), 4);
  EXPECT_NE(expired.wait(60s), std::optional<int>(0));
  EXPECT_NE(testing::read_file(expired.log_path()).find("certificate expired"), std::string::npos)
      << testing::read_file(expired.log_path());
  // The server names each participant that never authenticated, once it has
  // left (if its goodbye arrives) or its 10 s grace period has passed.
  const auto refusal_lines = [&] {
    const std::string log = testing::read_file(s.log_path());
    std::size_t lines = 0;
    for (std::size_t at = log.find("refused (no certificate"); at != std::string::npos;
         at = log.find("refused (no certificate", at + 1))
      ++lines;
    return lines;
  };
  for (int i = 0; i < 600 && refusal_lines() < 2; ++i) std::this_thread::sleep_for(100ms);
  EXPECT_EQ(refusal_lines(), 2u) << testing::read_file(s.log_path());
  s.signal(SIGTERM);
  expect_exit(s, 0);
  EXPECT_GE(json("permitted")["frames_verified"].get<double>(), 30);
  for (const char* name : {"no-certificate", "other-ca"}) {
    const Json c = json(name);
    EXPECT_EQ(c["frames_received"], 0) << name << ": " << c.dump();
  }
  // The server counted the two it named.
  const Json security = json("server")["security"];
  EXPECT_EQ(security["enabled"], true) << security.dump();
  EXPECT_EQ(security["participants_refused"], 2) << security.dump();
  EXPECT_GE(security["participants_authenticated"].get<double>(), 2) << security.dump();
}

// Its own plugins accept the rogue server's folder (its permissions CA signed
// its permissions); the headset checks them against the deployment's
// permissions CA and takes nothing from it.
TEST_F(SecuredStream, AServerWithPermissionsOfAForeignCaReachesNoHeadset) {
  domain_ = 75;
  Process rogue = server(test_pki().folder("rogue-server"), domain_);
  Process headset = client("headset", test_pki().folder("headset-1"), 6);
  expect_exit(headset, 0);
  ASSERT_TRUE(rogue.running()) << "the rogue server did not run: "
                               << testing::read_file(rogue.log_path());
  rogue.signal(SIGTERM);
  expect_exit(rogue, 0);
  EXPECT_GT(json("server")["frames_published"].get<double>(), 30) << json("server").dump();
  const Json c = json("headset");
  EXPECT_EQ(c["frames_received"], 0) << c.dump();
  EXPECT_EQ(c["frames_verified"], 0) << c.dump();
  // Cyclone's remote validation, as the headset logs it.
  EXPECT_NE(testing::read_file(headset.log_path()).find("permissions from plugin"),
            std::string::npos)
      << testing::read_file(headset.log_path());
}

TEST_F(SecuredStream, ABadFolderStopsTheServerAndTheClientAtStart) {
  domain_ = 72;
  const std::vector<std::pair<std::string, std::string>> bad{
      {"server-tampered-governance", "governance.p7s: signature does not verify"},
      {"server-tampered-permissions", "permissions.p7s: signature does not verify"},
      {"headset-expired", "identity.pem: certificate expired"},
      {"headset-future", "identity.pem: certificate not yet valid"},
      {"foreign-identity", "identity.pem: not signed by the identity CA"}};
  for (const auto& [name, reason] : bad) {
    Process s = server(test_pki().folder(name), domain_);
    expect_exit(s, 2);
    EXPECT_NE(testing::read_file(s.log_path()).find(reason), std::string::npos)
        << name << ": " << testing::read_file(s.log_path());
    Process c = client("client", test_pki().folder(name), 1);
    EXPECT_NE(c.wait(60s), std::optional<int>(0)) << name;
    EXPECT_NE(testing::read_file(c.log_path()).find(reason), std::string::npos)
        << name << ": " << testing::read_file(c.log_path());
  }
}

TEST_F(SecuredStream, ALoopbackCaptureHoldsStreamInfoBytesOnlyWithoutSecurity) {
  domain_ = 73;  // and 74, secured
  ASSERT_EQ(::geteuid(), 0u) << "tcpdump on lo needs root (as tests/run.sh and CI run)";
  EXPECT_TRUE(capture_stream(domain_, false, path("unsecured.pcap")).holds_stream_info)
      << "the unsecured capture does not hold the StreamInfo: the test could not fail";
  const Capture secured = capture_stream(domain_ + 1, true, path("secured.pcap"));
  // The StreamInfo crossed the wire (a headset read it), so the capture holds
  // at least its size: an empty capture proves nothing.
  ASSERT_GE(secured.payload_bytes, static_cast<double>(secured.stream_info_size))
      << "the secured capture missed the traffic";
  EXPECT_FALSE(secured.holds_stream_info) << "StreamInfo bytes on the wire of a secured run";
}

}  // namespace
}  // namespace lungstream
