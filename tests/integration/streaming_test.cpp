// The main job end to end: lungstream-server and lungstream-client as separate
// processes over real Cyclone DDS, on the loopback-only profile, a domain per
// test. The test process itself watches the stream through the SDK (to know
// when the server is up and where its sequence is) and, in one test, plays a
// hostile publisher.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "lungstream/proto/dds.h"
#include "lungstream/sdk/client.h"
#include "process.h"
#include "stream_watch.h"

namespace lungstream {
namespace {

using namespace std::chrono_literals;
using testing::Process;
using Json = nlohmann::json;

class Streaming : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("CYCLONEDDS_URI", (std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE).c_str(), 1);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    out_ = std::filesystem::path(LUNGSTREAM_TEST_OUT) / info->name();
    std::filesystem::remove_all(out_);
    std::filesystem::create_directories(out_);
    // A domain per test, so a stray process of one test never feeds another
    // (150-199: tests/server uses 101-119, tests/sdk 211-217, ClientProgram 221).
    static const std::map<std::string, std::uint32_t> domains{
        {"ThreeClientsVerifyTheFramesOfA100kVertexLungAt60Hz", 150},
        {"ALateJoinerVerifiesItsFirstFrameWithinOneKeyframeInterval", 151},
        {"ClientsResumeWhenTheServerIsKilledAndRestarted", 152},
        {"AStoppedClientSlowsNeitherTheServerNorTheOthers", 153},
        {"HostileMessagesOnEveryTopicAreRejectedAndCounted", 154},
        {"TwoStreamsShareADomain", 155}};
    const auto found = domains.find(info->name());
    ASSERT_NE(found, domains.end()) << "give " << info->name() << " a domain of its own";
    domain_ = found->second;
  }

  std::string path(const std::string& name) const { return (out_ / name).string(); }

  Process server(const std::string& name, const std::string& stream_id,
                 std::vector<std::string> extra) {
    std::vector<std::string> argv{LUNGSTREAM_SERVER_BIN, "--domain", std::to_string(domain_),
                                  "--stream-id", stream_id, "--stats-json", path(name + ".json")};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return Process::spawn(argv, path(name + ".log"));
  }

  Process client(const std::string& name, const std::string& stream_id, double seconds) {
    return Process::spawn({LUNGSTREAM_CLIENT_BIN, "--domain", std::to_string(domain_),
                           "--stream-id", stream_id, "--duration-s", std::to_string(seconds),
                           "--stats-json", path(name + ".json"), "--client-id", name},
                          path(name + ".log"));
  }

  // An in-process SDK client that has verified a frame of the stream: the
  // server is up (building a 100k model takes a few seconds).
  std::unique_ptr<sdk::Client> watch(const std::string& stream_id) {
    sdk::ClientOptions o;
    o.domain = domain_;
    o.stream_id = stream_id;
    o.client_id = "test-watcher";
    auto watcher = testing::watch_stream(o, 120s).value();
    EXPECT_NE(watcher->latest(), nullptr) << "no frame of stream " << stream_id;
    return watcher;
  }

  Json json(const std::string& name) const {
    const std::string text = testing::read_file(path(name + ".json"));
    EXPECT_FALSE(text.empty()) << "no " << path(name + ".json");
    return text.empty() ? Json::object() : Json::parse(text);
  }

  // Waits for a clean exit and shows the log when it was not.
  void expect_exit_ok(Process& p, std::chrono::seconds limit = 60s) {
    const std::optional<int> code = p.wait(limit);
    EXPECT_EQ(code, std::optional<int>(0)) << testing::read_file(p.log_path());
  }

  void stop_server(Process& p) {
    p.signal(SIGTERM);
    expect_exit_ok(p);
  }

  // A client verified at least 95% of the frames the server published while
  // it was following, and none failed its checksum.
  static void expect_verified(const Json& c, double share = 0.95) {
    ASSERT_FALSE(c["first_seq"].is_null()) << c.dump();
    const double span = c["last_seq"].get<double>() - c["first_seq"].get<double>() + 1;
    EXPECT_GE(c["frames_verified"].get<double>(), share * span) << c.dump();
    EXPECT_GE(c["frames_verified"].get<double>(), 30) << c.dump();
    EXPECT_EQ(c["checksum_failures"], 0) << c.dump();
  }

  std::filesystem::path out_;
  std::uint32_t domain_ = 0;
};

TEST_F(Streaming, ThreeClientsVerifyTheFramesOfA100kVertexLungAt60Hz) {
  Process s = server("server", "lung", {"--mesh", "builtin:100000", "--rate-hz", "60"});
  watch("lung").reset();
  std::vector<Process> clients;
  for (int i = 0; i < 3; ++i) clients.push_back(client("client" + std::to_string(i), "lung", 10));
  for (Process& c : clients) expect_exit_ok(c);
  stop_server(s);
  const Json server_stats = json("server");
  for (int i = 0; i < 3; ++i) {
    const Json c = json("client" + std::to_string(i));
    expect_verified(c);
    EXPECT_EQ(c["vertices"], server_stats["vertices"]);
  }
}

TEST_F(Streaming, ALateJoinerVerifiesItsFirstFrameWithinOneKeyframeInterval) {
  // Scheduled keyframes every 5 s (300 frames): the late joiner must not wait
  // for the cadence; the newest keyframe is kept for it (transient-local).
  Process s = server("server", "lung",
                     {"--mesh", "builtin:20000", "--rate-hz", "60", "--keyframe-interval-s", "5"});
  auto watcher = watch("lung");
  Process early = client("early", "lung", 9);
  // Join one whole keyframe interval (300 frames) after the stream's newest keyframe.
  ASSERT_TRUE(testing::wait_for_seq(*watcher, watcher->latest()->seq + 300, 60s));
  const std::uint64_t seq_at_join = watcher->latest()->seq;
  Process late = client("late", "lung", 3);
  expect_exit_ok(late);
  expect_exit_ok(early);
  stop_server(s);
  const Json j = json("late");
  ASSERT_FALSE(j["first_seq"].is_null()) << j.dump();
  // Well inside the 300-frame cadence: the kept keyframe (or one asked for)
  // comes at once; waiting for the next scheduled one would take up to 5 s.
  EXPECT_LE(j["first_seq"].get<std::uint64_t>(), seq_at_join + 60) << j.dump();
  EXPECT_EQ(j["checksum_failures"], 0);
  std::printf("late joiner: first verified frame %s ms after start (seq %llu, stream at %llu)\n",
              j["first_frame_ms"].dump().c_str(),
              static_cast<unsigned long long>(j["first_seq"].get<std::uint64_t>()),
              static_cast<unsigned long long>(seq_at_join));
}

TEST_F(Streaming, ClientsResumeWhenTheServerIsKilledAndRestarted) {
  const std::vector<std::string> args{"--mesh", "builtin:20000", "--rate-hz", "60"};
  Process first = server("server1", "lung", args);
  auto watcher = watch("lung");
  std::vector<Process> clients;
  // A killed server's writers are gone only when its DDS lease ends (Cyclone's
  // default: 10 s), and a client follows a new server only then, so the
  // clients run long enough to see the second stream for several seconds.
  for (int i = 0; i < 2; ++i) clients.push_back(client("client" + std::to_string(i), "lung", 24));
  // Three seconds of stream (180 frames) for the clients to follow first.
  ASSERT_TRUE(testing::wait_for_seq(*watcher, watcher->latest()->seq + 180, 60s));
  first.signal(SIGKILL);
  EXPECT_EQ(first.wait(10s), std::optional<int>(128 + SIGKILL));
  // The clients see the first server's stream go stale before the second starts.
  ASSERT_TRUE(testing::wait_for_state(*watcher, sdk::ConnectionState::stale, 30s));
  Process second = server("server2", "lung", args);
  for (Process& c : clients) expect_exit_ok(c);
  stop_server(second);
  for (int i = 0; i < 2; ++i) {
    const Json c = json("client" + std::to_string(i));
    ASSERT_EQ(c["streams"].size(), 2u) << c.dump();
    EXPECT_GE(c["streams"][0]["frames_verified"], 30) << c.dump();
    EXPECT_GE(c["streams"][1]["frames_verified"], 60) << c.dump();
    EXPECT_EQ(c["streams"][1]["generation"], 2) << c.dump();
    EXPECT_NE(c["streams"][0]["server_id"], c["streams"][1]["server_id"]) << c.dump();
    EXPECT_EQ(c["checksum_failures"], 0) << c.dump();
  }
}

TEST_F(Streaming, AStoppedClientSlowsNeitherTheServerNorTheOthers) {
  Process s = server("server", "lung", {"--mesh", "builtin:100000", "--rate-hz", "60"});
  auto watcher = watch("lung");
  Process a = client("a", "lung", 10), b = client("b", "lung", 10), stuck = client("stuck", "lung", 10);
  ASSERT_TRUE(testing::wait_for_seq(*watcher, watcher->latest()->seq + 60, 60s));
  stuck.signal(SIGSTOP);  // stops reading and acknowledging, mid-stream
  expect_exit_ok(a);
  expect_exit_ok(b);
  stuck.signal(SIGCONT);
  expect_exit_ok(stuck);
  stop_server(s);
  expect_verified(json("a"));
  expect_verified(json("b"));
  const Json j = json("server");
  const double published = j["frames_published"], skipped = j["frames_skipped"];
  EXPECT_LE(skipped, 0.05 * (published + skipped)) << j.dump();
  EXPECT_EQ(j["publish_errors"], 0) << j.dump();
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST_F(Streaming, HostileMessagesOnEveryTopicAreRejectedAndCounted) {
  Process s = server("server", "lung", {"--mesh", "builtin:5000", "--rate-hz", "60"});
  auto watcher = watch("lung");
  Process c = client("client", "lung", 6);
  auto participant = dds::Participant::create({domain_, {}, {}}).value();
  std::vector<dds::Writer> writers;
  for (const proto::TopicSpec* t : {&proto::kStreamTopic, &proto::kKeyframeTopic, &proto::kFrameTopic,
                                    &proto::kControlTopic, &proto::kStatusTopic})
    writers.push_back(dds::Writer::create(participant, *t).value());

  std::mt19937 rng(5);
  const auto random_bytes = [&](std::size_t n) {
    std::string b(n, '\0');
    for (char& ch : b) ch = static_cast<char>(rng());
    return b;
  };
  v1::StreamInfo absurd;
  absurd.set_stream_id("lung");
  absurd.set_protocol_version(proto::kProtocolVersion);
  absurd.set_vertex_count(4'000'000'000u);
  absurd.set_triangle_count(4'000'000'000u);
  absurd.set_stream_start_time_ns(42);
  v1::Frame huge;  // a payload that claims 4G vertices
  huge.set_stream_id("lung");
  huge.set_protocol_version(proto::kProtocolVersion);
  huge.set_seq(1u << 30);
  huge.set_predicted_from(1u << 30);
  huge.set_kind(v1::FRAME_KIND_KEYFRAME);
  huge.set_payload(std::string("\x01\x00\xff\xff\xff\xff", 6));
  v1::Frame old_version = huge;
  old_version.set_protocol_version(proto::kProtocolVersion + 1);
  v1::Frame wrong_id = huge;
  wrong_id.set_stream_id("someone-else");
  v1::Control control;
  control.set_stream_id("lung");
  control.set_protocol_version(9);
  control.mutable_keyframe_request();

  // One round of hostile samples every 6 frames of the real stream (0.1 s at 60 Hz).
  for (int round = 0; round < 20; ++round) {
    const std::uint64_t seq = 1'000'000 + static_cast<std::uint64_t>(round);
    for (dds::Writer& w : writers) {
      EXPECT_TRUE(w.write("lung", seq, bytes_of(random_bytes(1 + rng() % 5000))));
      EXPECT_TRUE(w.write("lung", seq, 77, bytes_of(random_bytes(64))));  // wrong envelope version
      EXPECT_TRUE(w.write("lung", seq, {}));                                // empty payload
    }
    EXPECT_TRUE(writers[0].write("lung", seq, bytes_of(absurd.SerializeAsString())));
    for (dds::Writer* w : {&writers[1], &writers[2]}) {
      EXPECT_TRUE(w->write("lung", huge.seq(), bytes_of(huge.SerializeAsString())));
      EXPECT_TRUE(w->write("lung", seq, bytes_of(old_version.SerializeAsString())));
      EXPECT_TRUE(w->write("lung", seq, bytes_of(wrong_id.SerializeAsString())));
    }
    EXPECT_TRUE(writers[3].write("lung", seq, bytes_of(control.SerializeAsString())));
    ASSERT_TRUE(testing::wait_for_seq(*watcher, watcher->latest()->seq + 6, 30s));
  }
  expect_exit_ok(c);
  stop_server(s);  // still running: nothing crashed it
  const Json cj = json("client");
  EXPECT_GT(cj["rejected_messages"].get<int>(), 20) << cj.dump();
  EXPECT_EQ(cj["checksum_failures"], 0) << cj.dump();
  EXPECT_EQ(cj["stream_changes"], 1) << cj.dump();  // the absurd StreamInfo was not adopted
  // The test's own writers are another participant: their frames are not the server's.
  EXPECT_GT(cj["foreign_samples"].get<int>(), 0) << cj.dump();
  EXPECT_GE(cj["frames_verified"], 60) << cj.dump();
  const Json sj = json("server");
  EXPECT_GT(sj["control"]["rejected"].get<int>(), 20) << sj.dump();
}

TEST_F(Streaming, TwoStreamsShareADomain) {
  Process left = server("left", "left", {"--mesh", "builtin:3000"});
  Process right = server("right", "right", {"--mesh", "builtin:6000"});
  watch("left").reset();
  watch("right").reset();
  Process l = client("left-client", "left", 4), r = client("right-client", "right", 4);
  expect_exit_ok(l);
  expect_exit_ok(r);
  stop_server(left);
  stop_server(right);
  const Json lj = json("left-client"), rj = json("right-client");
  expect_verified(lj);
  expect_verified(rj);
  EXPECT_EQ(lj["vertices"], json("left")["vertices"]);
  EXPECT_EQ(rj["vertices"], json("right")["vertices"]);
  EXPECT_NE(lj["vertices"], rj["vertices"]);
}

}  // namespace
}  // namespace lungstream
