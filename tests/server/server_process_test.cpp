// The real lungstream-server over real Cyclone DDS, on the loopback profile
// (no multicast, no other host). Every test uses its own domain id (101-139),
// so they run in parallel. Nothing here asserts a wall-clock time: the
// deadlines only keep a broken server from hanging the suite.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lungstream/codec/codec.h"
#include "lungstream/proto/dds.h"
#include "lungstream/proto/proto.h"
#include "lungstream/proto/stream_codec.h"
#include "lungstream/v1/envelope.h"
#include "test_files.h"

extern char** environ;

namespace lungstream::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using testing::scratch_dir;

const std::string kLoopback = "file://" LUNGSTREAM_LOOPBACK_XML;
constexpr auto kPatience = 60s;  // generous: ctest -j2 on two cores, sanitizers

// One lungstream-server (or test helper) process, its stderr in a file.
class ServerProcess {
 public:
  ServerProcess(const std::vector<std::string>& args, const std::filesystem::path& log,
                const char* binary = LUNGSTREAM_SERVER_BINARY)
      : log_(log) {
    std::vector<std::string> argv_strings{binary};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_strings) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_strings{"CYCLONEDDS_URI=" + kLoopback};
    for (char** e = environ; *e != nullptr; ++e)
      if (std::string_view(*e).substr(0, 15) != "CYCLONEDDS_URI=" &&
          std::string_view(*e).substr(0, 11) != "LUNGSTREAM_")
        env_strings.emplace_back(*e);
    std::vector<char*> envp;
    for (std::string& e : env_strings) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      ADD_FAILURE() << "cannot start " << argv[0];
      pid_ = -1;
    }
  }
  ~ServerProcess() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  void signal(int number) { ::kill(pid_, number); }
  pid_t pid() const { return pid_; }
  // The exit code, or nullopt when it did not exit in time or died of a signal.
  std::optional<int> wait_exit(std::chrono::seconds patience = kPatience) {
    const auto deadline = Clock::now() + patience;
    while (!status_ && Clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_)
        status_ = status;
      else
        std::this_thread::sleep_for(10ms);
    }
    if (!status_ || !WIFEXITED(*status_)) return std::nullopt;
    return WEXITSTATUS(*status_);
  }
  std::string log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, false);
}

dds::ParticipantOptions loopback_participant(std::uint32_t domain) {
  dds::ParticipantOptions options;
  options.domain = domain;
  options.config = kLoopback;
  return options;
}

// A subscriber in the test process: StreamInfo and both frame topics.
struct Subscriber {
  explicit Subscriber(std::uint32_t domain)
      : participant(dds::Participant::create(loopback_participant(domain)).value()),
        stream(dds::Reader::create(participant, proto::kStreamTopic).value()),
        keyframes(dds::Reader::create(participant, proto::kKeyframeTopic).value()),
        frames(dds::Reader::create(participant, proto::kFrameTopic).value()),
        control(dds::Writer::create(participant, proto::kControlTopic).value()),
        breathing(dds::Writer::create(participant, proto::kBreathingControlTopic).value()) {}

  void poll() {
    stream.take([&](const dds::EnvelopeView& e) {
      auto parsed = proto::parse_stream_info(e.payload, e.stream_id);
      ASSERT_TRUE(parsed) << parsed.error().message;
      infos[std::string(e.stream_id)] = *parsed;
      ++info_samples;
    });
    for (dds::Reader* reader : {&keyframes, &frames})
      reader->take([&](const dds::EnvelopeView& e) {
        auto parsed = proto::parse_frame(e.payload, e.stream_id);
        ASSERT_TRUE(parsed) << parsed.error().message;
        EXPECT_EQ(parsed->seq(), e.seq);
        EXPECT_EQ(parsed->kind() == v1::FRAME_KIND_KEYFRAME, reader == &keyframes);
        received[std::string(e.stream_id)][parsed->seq()] = *parsed;
      });
  }
  // Polls until done() or the deadline; returns done().
  template <typename Done>
  bool poll_until(Done done, std::chrono::seconds patience = kPatience) {
    const auto deadline = Clock::now() + patience;
    while (Clock::now() < deadline) {
      poll();
      if (done()) return true;
      std::this_thread::sleep_for(2ms);
    }
    return done();
  }
  std::size_t keyframe_count(const std::string& id) {
    std::size_t n = 0;
    for (const auto& [seq, f] : received[id]) n += f.kind() == v1::FRAME_KIND_KEYFRAME;
    return n;
  }

  // A new request_seq per message, as a real client numbers them; on the
  // control topic, or on breathing_control when asked.
  void send(v1::Control c, std::string_view envelope_id,
            std::uint32_t version = proto::kProtocolVersion, bool on_breathing_topic = false) {
    c.set_request_seq(control_seq + 1);
    std::vector<std::uint8_t> bytes(c.ByteSizeLong());
    c.SerializeToArray(bytes.data(), static_cast<int>(bytes.size()));
    send_bytes(bytes, envelope_id, version, on_breathing_topic);
  }
  void send_bytes(std::span<const std::uint8_t> bytes, std::string_view envelope_id,
                  std::uint32_t version = proto::kProtocolVersion, bool on_breathing_topic = false) {
    ASSERT_TRUE((on_breathing_topic ? breathing : control).write(envelope_id, ++control_seq, version, bytes));
  }

  dds::Participant participant;
  dds::Reader stream, keyframes, frames;
  dds::Writer control, breathing;
  std::uint64_t control_seq = 0;
  std::map<std::string, v1::StreamInfo> infos;
  std::size_t info_samples = 0;
  std::map<std::string, std::map<std::uint64_t, v1::Frame>> received;
};

v1::Control keyframe_request(const std::string& stream) {
  v1::Control c;
  c.set_stream_id(stream);
  c.set_protocol_version(proto::kProtocolVersion);
  c.set_client_id("server-process-test");
  c.set_request_seq(1);
  c.mutable_keyframe_request()->set_reason(v1::KeyframeRequest::REASON_MISSING_FRAME);
  return c;
}

std::vector<std::string> server_args(std::uint32_t domain, const std::string& stream_id,
                                     const std::filesystem::path& stats,
                                     std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--domain",     std::to_string(domain), "--stream-id",
                                stream_id,      "--stats-json",         stats.string(),
                                "--metrics-interval-s", "1"};
  if (std::find(extra.begin(), extra.end(), "--mesh") == extra.end())
    args.insert(args.end(), {"--mesh", "builtin:2000"});
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Frames from the first keyframe on, decoded in seq order; returns how many
// decoded, and fails the test on any frame that does not decode bit-exactly
// while its reference is at hand.
std::size_t decode_all(const v1::StreamInfo& info,
                       const std::map<std::uint64_t, v1::Frame>& frames) {
  auto decoder = proto::StreamDecoder::create(info);
  EXPECT_TRUE(decoder) << decoder.error().message;
  if (!decoder) return 0;
  const std::size_t values = std::size_t{decoder->vertex_count()} * 3;
  std::map<std::uint64_t, std::vector<std::int32_t>> decoded;
  for (const auto& [seq, frame] : frames) {
    std::vector<std::int32_t> out(values);
    std::span<const std::int32_t> reference;
    // A predicted frame names the previous frame, or itself when the codec
    // chose the basis and it needs no earlier frame.
    if (frame.kind() == v1::FRAME_KIND_PREDICTED && frame.predicted_from() != seq) {
      EXPECT_EQ(frame.predicted_from(), seq - 1) << "predicted from the previous frame";
      auto it = decoded.find(frame.predicted_from());
      if (it == decoded.end()) continue;  // a gap (volatile topic): wait for a keyframe
      reference = it->second;
    }
    auto result = decoder->decode(frame, reference, out);
    EXPECT_TRUE(result) << "seq " << seq << ": " << result.error().message;
    if (!result) continue;
    EXPECT_TRUE(result->checksum_matches) << "seq " << seq;
    EXPECT_EQ(result->checksum, frame.checksum());
    decoded[seq] = std::move(out);
  }
  return decoded.size();
}

TEST(ServerProcess, StreamsDecodableFramesAndStopsCleanlyOnSigterm) {
  constexpr std::uint32_t kDomain = 101;
  const auto dir = scratch_dir();
  Subscriber sub(kDomain);
  ServerProcess server(server_args(kDomain, "lung", dir / "stats.json",
                                   {"--rate-hz", "30", "--keyframe-interval-s", "0.2"}),
                       dir / "server.log");
  const auto start_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
  auto& frames = sub.received["lung"];
  ASSERT_TRUE(sub.poll_until([&] { return sub.infos.count("lung") && frames.size() >= 60; }))
      << server.log();

  // StreamInfo: what a client needs to place and decode the lung.
  const v1::StreamInfo& info = sub.infos["lung"];
  EXPECT_EQ(info.stream_id(), "lung");
  EXPECT_EQ(info.protocol_version(), proto::kProtocolVersion);
  EXPECT_GT(info.vertex_count(), 1800u);
  EXPECT_GT(info.triangle_count(), 3000u);
  EXPECT_FALSE(info.topology().empty());
  EXPECT_FALSE(info.codec().basis().empty());
  EXPECT_EQ(info.codec().id(), v1::CODEC_ID_LUNGSTREAM_GRID);
  EXPECT_EQ(info.codec().keyframe_interval_frames(), 6u);
  EXPECT_DOUBLE_EQ(info.frame_rate_hz(), 30.0);
  EXPECT_DOUBLE_EQ(info.grid().step_mm(), codec::kDefaultStepMm);
  EXPECT_EQ(info.units(), v1::LENGTH_UNIT_MILLIMETRE);
  EXPECT_EQ(info.anatomical_frame().convention(), v1::AnatomicalFrame::CONVENTION_LPS);
  EXPECT_EQ(info.anatomical_frame().posture(), v1::AnatomicalFrame::POSTURE_UPRIGHT);
  EXPECT_EQ(info.anatomical_frame().side(), v1::AnatomicalFrame::SIDE_BOTH);
  std::map<std::string, v1::Fiducial> fiducials;
  for (const v1::Fiducial& f : info.fiducials()) fiducials[f.name()] = f;
  ASSERT_TRUE(fiducials.count("apex_left") && fiducials.count("apex_right") &&
              fiducials.count("centroid"));
  EXPECT_GT(fiducials["apex_left"].x_mm(), 0);  // LPS: +x is the patient's left
  EXPECT_LT(fiducials["apex_right"].x_mm(), 0);
  EXPECT_GT(fiducials["apex_left"].z_mm(), fiducials["centroid"].z_mm());
  EXPECT_DOUBLE_EQ(info.breathing().breaths_per_min(), 15.0);
  EXPECT_DOUBLE_EQ(info.breathing().inspiratory_expiratory_ratio(), 0.5);
  EXPECT_DOUBLE_EQ(info.breathing().functional_residual_capacity_ml(), 2400.0);
  EXPECT_DOUBLE_EQ(info.breathing().tidal_volume_ml(), 500.0);
  EXPECT_EQ(info.breathing().preset(), "normal");
  EXPECT_GT(info.stream_start_time_ns(), start_ns - 60'000'000'000);
  EXPECT_LT(info.stream_start_time_ns(), start_ns + 60'000'000'000);

  // Frames: seq +1 per frame across both kinds, time and breathing filled in.
  std::optional<std::uint64_t> first_key;
  std::vector<std::uint64_t> key_seqs;
  std::int64_t previous_time = 0;
  std::optional<std::int64_t> previous_depicted;
  for (const auto& [seq, f] : frames) {
    EXPECT_EQ(f.stream_id(), "lung");
    EXPECT_GE(f.server_time_ns(), info.stream_start_time_ns());
    EXPECT_GE(f.server_time_ns(), previous_time);
    previous_time = f.server_time_ns();
    // The depicted instant: a slot of the 30 Hz grid, later for every later
    // frame, and on the clock of the publish time (published after its slot
    // was due; the second only absorbs the server clock being slewed).
    EXPECT_GE(f.depicts_time_ns(), info.stream_start_time_ns());
    EXPECT_LE(f.depicts_time_ns(), f.server_time_ns() + 1'000'000'000) << "seq " << seq;
    if (previous_depicted) {
      const std::int64_t step = f.depicts_time_ns() - *previous_depicted;
      EXPECT_GT(step, 0) << "seq " << seq;
      const double slots = static_cast<double>(step) * 30.0 / 1e9;
      EXPECT_GE(slots, 0.999) << "seq " << seq;
      EXPECT_NEAR(slots, std::round(slots), 1e-6) << "seq " << seq << ": not on the slot grid";
    }
    previous_depicted = f.depicts_time_ns();
    EXPECT_TRUE(f.phase() == v1::BREATHING_PHASE_INHALATION ||
                f.phase() == v1::BREATHING_PHASE_EXHALATION);
    EXPECT_GE(f.phase_fraction(), 0.0);
    EXPECT_LE(f.phase_fraction(), 1.0);
    EXPECT_GT(f.volume_ml(), 2390.0);
    EXPECT_LT(f.volume_ml(), 2910.0);
    EXPECT_TRUE(std::isfinite(f.pressure_cmh2o()));
    if (f.kind() == v1::FRAME_KIND_KEYFRAME) {
      EXPECT_EQ(f.predicted_from(), seq);
      key_seqs.push_back(seq);
    }
  }
  ASSERT_GE(key_seqs.size(), 2u);
  // Bit-exact reconstruction of every frame whose chain was received.
  EXPECT_GE(decode_all(info, frames), 30u);

  server.signal(SIGTERM);
  ASSERT_EQ(server.wait_exit(), 0) << server.log();
  const nlohmann::json stats = read_json(dir / "stats.json");
  ASSERT_TRUE(stats.is_object()) << server.log();
  for (const char* key :
       {"frames_published", "keyframes", "forced_keyframes", "frames_skipped", "rate_hz",
        "vertices", "bytes_per_frame_mean", "deform_ms", "quantize_ms", "encode_ms", "publish_ms",
        "total_ms", "cpu_ms", "frame_interval_jitter_ms", "matched_readers", "rejected_control_messages"})
    EXPECT_TRUE(stats.contains(key)) << key;
  for (const char* stage :
       {"deform_ms", "quantize_ms", "encode_ms", "publish_ms", "total_ms", "cpu_ms"})
    for (const char* field : {"mean", "p50", "p99", "max"})
      EXPECT_TRUE(stats[stage][field].is_number()) << stage << "." << field;
  EXPECT_GE(stats["frames_published"].get<std::size_t>(), frames.size());
  EXPECT_EQ(stats["vertices"].get<std::uint32_t>(), info.vertex_count());
  EXPECT_EQ(stats["rate_hz"].get<double>(), 30.0);
  EXPECT_GE(stats["matched_readers"]["stream"].get<int>(), 1);
  EXPECT_GE(stats["matched_readers"]["keyframe"].get<int>(), 1);
  EXPECT_GE(stats["matched_readers"]["frame"].get<int>(), 1);
  EXPECT_EQ(stats["rejected_control_messages"].get<int>(), 0);
  EXPECT_EQ(stats["forced_keyframes"].get<int>(), 0);
  // Keyframe cadence: every 6th frame. Skipped slots (a busy machine) move
  // the seq of a keyframe earlier, never later.
  const bool skipped = stats["frames_skipped"].get<int>() > 0;
  for (std::size_t i = 1; i < key_seqs.size(); ++i) {
    bool all_between = true;
    for (std::uint64_t s = key_seqs[i - 1]; s <= key_seqs[i]; ++s)
      all_between &= frames.count(s) > 0;
    if (!all_between) continue;
    if (skipped)
      EXPECT_LE(key_seqs[i] - key_seqs[i - 1], 6u);
    else
      EXPECT_EQ(key_seqs[i] - key_seqs[i - 1], 6u);
  }
  EXPECT_NE(server.log().find("stopped (SIGTERM)"), std::string::npos) << server.log();
}

TEST(ServerProcess, AKeyframeRequestForcesOneKeyframeAndHostileControlIsCounted) {
  constexpr std::uint32_t kDomain = 102;
  const auto dir = scratch_dir();
  Subscriber sub(kDomain);
  ServerProcess server(server_args(kDomain, "lung", dir / "stats.json",
                                   {"--rate-hz", "30", "--keyframe-interval-s", "1000"}),
                       dir / "server.log");
  auto& frames = sub.received["lung"];
  ASSERT_TRUE(sub.poll_until([&] {
    return sub.infos.count("lung") && sub.keyframe_count("lung") == 1 && frames.size() >= 5 &&
           sub.control.matched_readers() >= 1;
  })) << server.log();

  // Hostile first (the control writer is reliable and ordered, so the server
  // has taken all of them by the time it honours the request).
  std::mt19937 random(7);
  std::vector<std::uint8_t> junk(300);
  for (auto& b : junk) b = static_cast<std::uint8_t>(random());
  sub.send_bytes(junk, "lung");
  sub.send(keyframe_request("lung"), "lung", 99);  // wrong envelope version
  sub.send(keyframe_request("other"), "lung");     // payload of another stream
  sub.send(keyframe_request("other"), "other");    // another stream's: ignored
  sub.send(keyframe_request("lung"), "lung");
  ASSERT_TRUE(sub.poll_until([&] { return sub.keyframe_count("lung") >= 2; })) << server.log();

  server.signal(SIGINT);
  ASSERT_EQ(server.wait_exit(), 0) << server.log();
  const nlohmann::json stats = read_json(dir / "stats.json");
  ASSERT_TRUE(stats.is_object()) << server.log();
  EXPECT_EQ(stats["forced_keyframes"].get<int>(), 1);
  EXPECT_EQ(stats["keyframes"].get<int>(), 2);
  EXPECT_EQ(stats["rejected_control_messages"].get<int>(), 3);
  EXPECT_EQ(stats["control"]["keyframe_requests"].get<int>(), 1);
  EXPECT_EQ(stats["control"]["other_streams"].get<int>(), 1);
  EXPECT_GE(decode_all(sub.infos["lung"], frames), 5u);
}

TEST(ServerProcess, TwoStreamsShareADomainAndControlReachesOnlyItsOwn) {
  constexpr std::uint32_t kDomain = 103;
  const auto dir = scratch_dir();
  Subscriber sub(kDomain);
  const std::vector<std::string> slow{"--rate-hz", "20", "--keyframe-interval-s", "1000"};
  ServerProcess left(server_args(kDomain, "left-lung", dir / "left.json", slow), dir / "left.log");
  ServerProcess right(server_args(kDomain, "right-lung", dir / "right.json", slow),
                      dir / "right.log");
  ASSERT_TRUE(sub.poll_until([&] {
    return sub.infos.count("left-lung") && sub.infos.count("right-lung") &&
           sub.keyframe_count("left-lung") == 1 && sub.keyframe_count("right-lung") == 1 &&
           sub.received["left-lung"].size() >= 5 && sub.received["right-lung"].size() >= 5 &&
           sub.control.matched_readers() >= 2;
  })) << left.log()
      << right.log();
  EXPECT_EQ(sub.infos["left-lung"].stream_id(), "left-lung");
  EXPECT_EQ(sub.infos["right-lung"].stream_id(), "right-lung");

  sub.send(keyframe_request("right-lung"), "right-lung");
  ASSERT_TRUE(sub.poll_until([&] { return sub.keyframe_count("right-lung") >= 2; })) << right.log();
  // The left server got the same sample: two more of its frames mean its
  // loop took control messages after that (it also does once more at stop).
  const std::size_t left_frames = sub.received["left-lung"].size();
  ASSERT_TRUE(sub.poll_until([&] { return sub.received["left-lung"].size() >= left_frames + 2; }))
      << left.log();
  left.signal(SIGTERM);
  right.signal(SIGTERM);
  ASSERT_EQ(left.wait_exit(), 0) << left.log();
  ASSERT_EQ(right.wait_exit(), 0) << right.log();
  const nlohmann::json l = read_json(dir / "left.json"), r = read_json(dir / "right.json");
  EXPECT_EQ(r["forced_keyframes"].get<int>(), 1);
  EXPECT_EQ(l["forced_keyframes"].get<int>(), 0);
  EXPECT_EQ(l["rejected_control_messages"].get<int>(), 0);
  EXPECT_EQ(l["control"]["other_streams"].get<int>(), 1);
  EXPECT_GE(decode_all(sub.infos["left-lung"], sub.received["left-lung"]), 5u);
  EXPECT_GE(decode_all(sub.infos["right-lung"], sub.received["right-lung"]), 5u);
}

TEST(ServerProcess, BreathingChangesWhenAllowedRepublishStreamInfo) {
  constexpr std::uint32_t kDomain = 104;
  const auto dir = scratch_dir();
  Subscriber sub(kDomain);
  ServerProcess server(server_args(kDomain, "lung", dir / "stats.json",
                                   {"--rate-hz", "20", "--keyframe-interval-s", "1000",
                                    "--allow-breathing-changes"}),
                       dir / "server.log");
  ASSERT_TRUE(sub.poll_until([&] {
    return sub.infos.count("lung") && sub.keyframe_count("lung") == 1 &&
           sub.breathing.matched_readers() >= 1 && sub.control.matched_readers() >= 1;
  })) << server.log();
  v1::Control bad = keyframe_request("lung");
  bad.mutable_breathing_change()->set_breaths_per_min(1000);
  sub.send(bad, "lung", proto::kProtocolVersion, true);
  v1::Control on_control = keyframe_request("lung");
  on_control.mutable_breathing_change()->set_breaths_per_min(25);
  sub.send(on_control, "lung");  // refused: breathing changes have a topic of their own
  v1::Control good = keyframe_request("lung");
  good.mutable_breathing_change()->set_breaths_per_min(20);
  sub.send(good, "lung", proto::kProtocolVersion, true);
  ASSERT_TRUE(sub.poll_until([&] {
    return sub.infos["lung"].breathing().breaths_per_min() == 20.0 &&
           sub.keyframe_count("lung") >= 2;
  })) << server.log();
  EXPECT_EQ(sub.infos["lung"].breathing().preset(), "");
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait_exit(), 0) << server.log();
  const nlohmann::json stats = read_json(dir / "stats.json");
  EXPECT_EQ(stats["rejected_control_messages"].get<int>(), 2);
  EXPECT_EQ(stats["control"]["breathing_on_control"].get<int>(), 1);
  EXPECT_EQ(stats["control"]["breathing_changes"].get<int>(), 1);
  EXPECT_GE(stats["forced_keyframes"].get<int>(), 1);
  EXPECT_NE(server.log().find("breathing changed"), std::string::npos);
}

TEST(ServerProcess, DurationEndsTheRunAndTheVulkanBackendStreamsTheSameWay) {
  constexpr std::uint32_t kDomain = 105;
  const auto dir = scratch_dir();
  // On lavapipe `vulkan` is honoured when asked for (auto would keep the
  // CPU); without any Vulkan device the server says so and exits 1.
  ServerProcess server(server_args(kDomain, "lung", dir / "stats.json",
                                   {"--duration-s", "1", "--deformer", "vulkan"}),
                       dir / "server.log");
  const std::optional<int> code = server.wait_exit();
  ASSERT_TRUE(code) << server.log();
  if (*code == 1 && server.log().find("Vulkan") != std::string::npos)
    GTEST_SKIP() << "no usable Vulkan device: " << server.log();
  ASSERT_EQ(*code, 0) << server.log();
  const nlohmann::json stats = read_json(dir / "stats.json");
  EXPECT_EQ(stats["deformer"], "vulkan");
  EXPECT_GE(stats["frames_published"].get<int>(), 1);
  EXPECT_NE(server.log().find("quantization on the GPU"), std::string::npos) << server.log();
}

TEST(ServerProcess, AReaderThatStopsTakingHoldsUpNeitherTheLoopNorOtherReaders) {
  constexpr std::uint32_t kDomain = 106;
  const auto dir = scratch_dir();
  // A headset in a process of its own whose reliable readers hold one sample
  // and are never taken from, so they stop acknowledging. The writers are
  // keep-last: that headset may lose its own samples, nobody else's.
  ServerProcess stalled({std::to_string(kDomain), kLoopback}, dir / "stalled.log",
                        LUNGSTREAM_STALLED_READER);
  auto stalled_says = [&](const std::string& what) {
    return stalled.log().find(what) != std::string::npos;
  };
  Subscriber sub(kDomain);
  ServerProcess server(server_args(kDomain, "lung", dir / "stats.json",
                                   {"--mesh", "builtin:20000", "--rate-hz", "30",
                                    "--keyframe-interval-s", "0.2"}),
                       dir / "server.log");
  auto& frames = sub.received["lung"];
  ASSERT_TRUE(sub.poll_until([&] { return stalled_says("matched") && !frames.empty(); }))
      << server.log() << stalled.log();
  ASSERT_TRUE(sub.poll_until([&] { return stalled_says("rejected"); }))
      << "the stalled reader never pushed back: " << stalled.log();
  // Then it freezes altogether (no acknowledgement, no reply to a heartbeat).
  stalled.signal(SIGSTOP);
  const std::uint64_t first = frames.rbegin()->first;
  // Ten seconds of stream at 30 Hz with the stalled reader frozen.
  constexpr std::uint64_t kFrames = 300;
  ASSERT_TRUE(sub.poll_until([&] { return frames.rbegin()->first >= first + kFrames; }))
      << server.log();
  // The healthy reader got every frame, in one unbroken chain.
  for (std::uint64_t seq = first; seq <= first + kFrames; ++seq)
    EXPECT_TRUE(frames.count(seq)) << "frame " << seq << " did not reach the healthy reader";
  EXPECT_GE(decode_all(sub.infos["lung"], frames), kFrames);

  server.signal(SIGTERM);
  ASSERT_EQ(server.wait_exit(), 0) << server.log();
  const nlohmann::json stats = read_json(dir / "stats.json");
  ASSERT_TRUE(stats.is_object()) << server.log();
  EXPECT_EQ(stats["publish_errors"].get<int>(), 0) << server.log();
  EXPECT_EQ(stats["forced_keyframes"].get<int>(), 0) << server.log();
  EXPECT_GE(stats["frames_published"].get<std::uint64_t>(), first + kFrames);
}

// The resident memory of a process, from /proc/PID/status, in bytes.
std::uint64_t rss_bytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.starts_with("VmRSS:")) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

// A hostile participant's writer of a client-to-server topic: the
// SmallEnvelope type as it is announced, but serializing without the bound,
// as a hand-made writer could.
struct UnboundedSmallWriter {
  UnboundedSmallWriter(const dds::Participant& participant, const proto::TopicSpec& spec) {
    const dds_topic_descriptor_t& d = lungstream_v1_SmallEnvelope_desc;
    // The 13 words idlc writes: key string, seq, version, payload, return,
    // key offset. The payload's bound is the word after its offset.
    constexpr std::size_t kPayloadOp = 7, kWords = 13;
    ops.assign(d.m_ops, d.m_ops + kWords);
    EXPECT_EQ(ops[kPayloadOp] & 0x00ff0000u, std::uint32_t{DDS_OP_TYPE_BSQ});
    ops[kPayloadOp + 2] = UINT32_MAX;
    descriptor = std::make_unique<dds_topic_descriptor_t>(d);
    descriptor->m_ops = ops.data();
    const std::string name(spec.name);
    dds_qos_t* qos = dds::make_qos(spec);
    topic = dds::Entity(dds_create_topic(participant.handle(), descriptor.get(), name.c_str(), qos, nullptr));
    writer = dds::Entity(dds_create_writer(participant.handle(), topic.handle(), qos, nullptr));
    dds_delete_qos(qos);
  }
  dds_return_t write(const std::string& key, std::span<const std::uint8_t> payload) {
    lungstream_v1_SmallEnvelope e{};
    key.copy(e.stream_id, sizeof e.stream_id - 1);
    e.seq = ++seq;
    e.protocol_version = proto::kProtocolVersion;
    e.payload._length = e.payload._maximum = static_cast<std::uint32_t>(payload.size());
    e.payload._buffer = const_cast<std::uint8_t*>(payload.data());
    return dds_write(writer.handle(), &e);
  }
  std::uint32_t matched() const {
    dds_publication_matched_status_t m{};
    dds_get_publication_matched_status(writer.handle(), &m);
    return m.current_count;
  }
  std::vector<std::uint32_t> ops;
  std::unique_ptr<dds_topic_descriptor_t> descriptor;
  dds::Entity topic, writer;
  std::uint64_t seq = 0;
};

// The frame loop's totals as its latest metrics line (one a second) or the
// stats file states them.
struct Slots {
  std::uint64_t published = 0, skipped = 0;
  std::uint64_t all() const { return published + skipped; }
};

Slots logged_slots(const std::string& log) {
  Slots latest;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    const auto in_all = line.find(" in all, ");
    const auto skipped = line.find(" skipped, ");
    if (line.find("metrics: ") == std::string::npos || in_all == std::string::npos ||
        skipped == std::string::npos)
      continue;
    const auto number_before = [&](std::size_t end) {
      const std::size_t begin = line.rfind(' ', end - 1) + 1;
      return std::stoull(line.substr(begin, end - begin));
    };
    latest = {number_before(in_all), number_before(skipped)};
  }
  return latest;
}

Slots stats_slots(const nlohmann::json& stats) {
  return {stats["frames_published"].get<std::uint64_t>(), stats["frames_skipped"].get<std::uint64_t>()};
}

// The stream kept publishing under load: frames published grew, and the
// slots skipped under load stay within a generous bound of the share the
// same run skipped before it (a loaded CI machine skips some either way; a
// frame loop held up by the load skips most).
void expect_kept_slots(Slots before, Slots baseline_end, Slots end) {
  ASSERT_GE(baseline_end.all(), before.all());
  ASSERT_GE(end.all(), baseline_end.all());
  const double baseline_slots = static_cast<double>(std::max<std::uint64_t>(1, baseline_end.all() - before.all()));
  const double baseline_share = static_cast<double>(baseline_end.skipped - before.skipped) / baseline_slots;
  const std::uint64_t load_slots = end.all() - baseline_end.all();
  const std::uint64_t load_skipped = end.skipped - baseline_end.skipped;
  EXPECT_GT(end.published, baseline_end.published + 30) << "frames stopped";
  EXPECT_LE(static_cast<double>(load_skipped),
            (std::min(baseline_share, 0.5) + 0.4) * static_cast<double>(load_slots))
      << load_skipped << " of " << load_slots << " slots skipped under load, " << baseline_share
      << " of the slots before it";
}

// A server streaming "lung" at 30 Hz, and a subscriber that saw its first frames.
struct StreamingServer {
  explicit StreamingServer(std::uint32_t domain)
      : dir(scratch_dir()),
        sub(domain),
        server(server_args(domain, "lung", dir / "stats.json", {"--rate-hz", "30"}),
               dir / "server.log") {
    EXPECT_TRUE(sub.poll_until([&] { return sub.infos.count("lung") && frames().size() >= 10; }))
        << server.log();
  }
  std::map<std::uint64_t, v1::Frame>& frames() { return sub.received["lung"]; }
  // Polls until 60 more frames arrived (two seconds of stream).
  void stream_on() {
    const std::uint64_t from = frames().rbegin()->first;
    EXPECT_TRUE(sub.poll_until([&] { return frames().rbegin()->first >= from + 60; })) << server.log();
  }
  // The slot totals before and after two seconds of stream without load.
  std::pair<Slots, Slots> baseline() {
    const Slots before = logged_slots(server.log());
    stream_on();
    const std::uint64_t logged_after = before.all() + 30;
    EXPECT_TRUE(sub.poll_until([&] { return logged_slots(server.log()).all() >= logged_after; }))
        << server.log();
    return {before, logged_slots(server.log())};
  }
  // SIGTERM, and the stats file.
  nlohmann::json stop() {
    server.signal(SIGTERM);
    EXPECT_EQ(server.wait_exit(), 0) << server.log();
    return read_json(dir / "stats.json");
  }
  std::filesystem::path dir;
  Subscriber sub;
  ServerProcess server;
};

TEST(ServerProcess, NewKeysOnControlAndStatusCostNoMemoryAndTheStreamKeepsItsRate) {
  StreamingServer run(120);
  Subscriber& sub = run.sub;
  dds::Writer status = dds::Writer::create(sub.participant, proto::kStatusTopic).value();
  ASSERT_TRUE(sub.poll_until([&] {
    return sub.control.matched_readers() >= 1 && status.matched_readers() >= 1;
  })) << run.server.log();
  const auto [before, baseline_end] = run.baseline();
  const std::uint64_t rss_before = rss_bytes(run.server.pid());
  // 40k new keys in about 20 s on each topic (more than 100k a minute),
  // each sample carrying 16 KiB, while the stream runs.
  const std::vector<std::uint8_t> filler(16 * 1024, 0x5a);
  constexpr int kKeys = 40000;
  for (int i = 0; i < kKeys; ++i) {
    const std::string key = "flood-" + std::to_string(i);
    (void)sub.control.write(key, 1, filler);
    (void)status.write(key, 1, filler);
    if (i % 200 == 0) {
      sub.poll();
      std::this_thread::sleep_for(100ms);
    }
  }
  run.stream_on();
  const std::uint64_t rss_after = rss_bytes(run.server.pid());
  EXPECT_LT(rss_after, rss_before + (100u << 20))
      << "RSS grew from " << rss_before << " to " << rss_after;
  const nlohmann::json stats = run.stop();
  ASSERT_TRUE(stats.is_object()) << run.server.log();
  expect_kept_slots(before, baseline_end, stats_slots(stats));
  // Cyclone dropped them before they became instances, and said so.
  EXPECT_GE(stats["dds"]["other_streams"].get<std::uint64_t>(), 2u * kKeys * 9 / 10);
  EXPECT_EQ(stats["control"]["received"].get<int>(), 0);
}

TEST(ServerProcess, TenMegabyteControlSamplesNeitherReachTheServerNorCostItsSlots) {
  StreamingServer run(121);
  UnboundedSmallWriter attacker(run.sub.participant, proto::kControlTopic);
  ASSERT_TRUE(run.sub.poll_until([&] { return attacker.matched() >= 1; })) << run.server.log();
  const auto [before, baseline_end] = run.baseline();
  v1::Control c = keyframe_request("lung");
  std::vector<std::uint8_t> huge(10u << 20, 0);
  c.SerializeToArray(huge.data(), static_cast<int>(c.ByteSizeLong()));  // a valid head, then junk
  for (int i = 0; i < 30; ++i) {  // 50 MB a second for 6 s
    EXPECT_GE(attacker.write("lung", huge), 0);
    run.sub.poll();
    std::this_thread::sleep_for(200ms);
  }
  run.stream_on();
  const nlohmann::json stats = run.stop();
  ASSERT_TRUE(stats.is_object()) << run.server.log();
  EXPECT_EQ(stats["control"]["received"].get<int>(), 0) << "an oversized sample reached the server";
  EXPECT_EQ(stats["control"]["rejected"].get<int>(), 0) << stats.dump();
  expect_kept_slots(before, baseline_end, stats_slots(stats));
}

TEST(ServerProcess, AControlFloodFromOneClientDoesNotStarveAnothersKeyframeRequests) {
  StreamingServer run(124);
  // The flooder: a participant of its own, as a second headset would be.
  dds::Participant flood_participant = dds::Participant::create(loopback_participant(124)).value();
  dds::Writer flood = dds::Writer::create(flood_participant, proto::kControlTopic).value();
  ASSERT_TRUE(run.sub.poll_until([&] {
    return flood.matched_readers() >= 1 && run.sub.control.matched_readers() >= 1;
  })) << run.server.log();
  const auto [before, baseline_end] = run.baseline();
  v1::Control request = keyframe_request("lung");
  request.set_client_id("flooder");
  constexpr int kQuietRequests = 10;
  std::uint64_t flood_seq = 0;
  for (int quiet = 0; quiet < kQuietRequests; ++quiet) {
    for (int i = 0; i < 2000; ++i) {  // thousands a second between two quiet requests
      request.set_request_seq(++flood_seq);
      std::vector<std::uint8_t> bytes(request.ByteSizeLong());
      request.SerializeToArray(bytes.data(), static_cast<int>(bytes.size()));
      (void)flood.write("lung", flood_seq, bytes);
    }
    v1::Control mine = keyframe_request("lung");
    mine.set_client_id("quiet-headset");
    run.sub.send(mine, "lung");
    run.sub.poll();
    std::this_thread::sleep_for(300ms);
  }
  run.stream_on();
  const nlohmann::json stats = run.stop();
  ASSERT_TRUE(stats.is_object()) << run.server.log();
  std::map<std::string, nlohmann::json> clients;
  for (const nlohmann::json& c : stats["control"]["per_client"]) clients[c["client_id"]] = c;
  ASSERT_TRUE(clients.count("quiet-headset")) << stats.dump();
  EXPECT_EQ(clients["quiet-headset"]["accepted"].get<int>(), kQuietRequests) << stats.dump();
  EXPECT_GT(clients["flooder"]["rate_limited"].get<int>(), 1000) << stats.dump();
  // What the flood overwrote in the shared history before the server took it
  // is counted: taken or unseen, the flooder's samples are accounted for (but
  // for the last few, which no later seq reveals).
  EXPECT_GE(stats["control"]["received"].get<std::uint64_t>() + stats["dds"]["unseen"].get<std::uint64_t>(),
            flood_seq * 95 / 100)
      << stats.dump();
  expect_kept_slots(before, baseline_end, stats_slots(stats));
}

TEST(ServerProcess, BreathingChangesAreRefusedWithoutTheFlagAndCoalescedWithIt) {
  constexpr std::uint32_t kDomain = 122;
  const auto dir = scratch_dir();
  Subscriber sub(kDomain);
  ServerProcess refusing(server_args(kDomain, "refusing", dir / "refusing.json", {"--rate-hz", "20"}),
                         dir / "refusing.log");
  ServerProcess allowing(server_args(kDomain, "allowing", dir / "allowing.json",
                                     {"--rate-hz", "20", "--allow-breathing-changes",
                                      "--breathing-change-interval-s", "1000"}),
                         dir / "allowing.log");
  ASSERT_TRUE(sub.poll_until([&] {
    return sub.infos.count("refusing") && sub.infos.count("allowing") &&
           sub.breathing.matched_readers() >= 2;
  })) << refusing.log() << allowing.log();
  for (const char* id : {"refusing", "allowing"})
    for (int i = 0; i < 20; ++i) {
      v1::Control change = keyframe_request(id);
      change.mutable_breathing_change()->set_breaths_per_min(10 + i);
      sub.send(change, id, proto::kProtocolVersion, true);
    }
  // The first change applies at once; the other 19 wait out the interval.
  ASSERT_TRUE(sub.poll_until([&] { return sub.infos["allowing"].breathing().breaths_per_min() != 15.0; }))
      << allowing.log();
  const std::size_t infos_seen = sub.info_samples;
  const std::size_t frames_before = sub.received["allowing"].size();
  ASSERT_TRUE(sub.poll_until([&] { return sub.received["allowing"].size() >= frames_before + 20; }));
  EXPECT_EQ(sub.info_samples, infos_seen) << "StreamInfo republished at the sender's rate";
  refusing.signal(SIGTERM);
  allowing.signal(SIGTERM);
  ASSERT_EQ(refusing.wait_exit(), 0) << refusing.log();
  ASSERT_EQ(allowing.wait_exit(), 0) << allowing.log();
  const nlohmann::json r = read_json(dir / "refusing.json"), a = read_json(dir / "allowing.json");
  // Every change that arrived was refused (a keep-last writer may drop some
  // of a burst before they arrive; none may be applied).
  EXPECT_GE(r["control"]["breathing_refused"].get<int>(), 1);
  EXPECT_EQ(r["control"]["breathing_refused"], r["control"]["received"]);
  EXPECT_EQ(r["control"]["breathing_applied"].get<int>(), 0);
  EXPECT_EQ(a["control"]["breathing_applied"].get<int>(), 1);
  // Several accepted (up to the client's burst), one applied: the rest waited.
  EXPECT_GE(a["control"]["breathing_changes"].get<int>(), 2);
  EXPECT_EQ(a["control"]["received"].get<int>(),
            a["control"]["breathing_changes"].get<int>() + a["control"]["rejected"].get<int>());
}

// The local address of the TCP socket listening on port, from /proc/net/tcp.
std::string listening_address(std::uint16_t port) {
  std::ifstream in("/proc/net/tcp");
  std::string line;
  char wanted[8];
  std::snprintf(wanted, sizeof wanted, ":%04X", port);
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, state;
    fields >> slot >> local >> remote >> state;
    if (state == "0A" && local.size() > 5 && local.substr(local.size() - 5) == wanted)
      return local.substr(0, local.size() - 5);
  }
  return {};
}

// The status code of GET path on 127.0.0.1:port; 0 when nothing answers.
int http_status(std::uint16_t port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const timeval timeout{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  int status = 0;
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: x\r\n\r\n";
  char reply[64] = {};
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0 &&
      ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
          static_cast<ssize_t>(request.size()) &&
      ::recv(fd, reply, sizeof reply - 1, MSG_WAITALL) > 12)
    status = std::atoi(reply + 9);  // "HTTP/1.1 200 OK"
  ::close(fd);
  return status;
}

TEST(ServerProcess, TheMetricsEndpointBindsLoopbackByDefaultAndServesHealth) {
  constexpr std::uint32_t kDomain = 123;
  const auto dir = scratch_dir();
  // A port free a moment ago (bound and released here).
  const int probe = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  ASSERT_EQ(::bind(probe, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  socklen_t length = sizeof address;
  ::getsockname(probe, reinterpret_cast<sockaddr*>(&address), &length);
  const std::uint16_t port = ntohs(address.sin_port);
  ::close(probe);
  Subscriber sub(kDomain);
  ServerProcess server(server_args(kDomain, "lung", dir / "stats.json",
                                   {"--metrics-port", std::to_string(port)}),
                       dir / "server.log");
  ASSERT_TRUE(sub.poll_until([&] { return !listening_address(port).empty(); })) << server.log();
  EXPECT_EQ(listening_address(port), "0100007F");  // 127.0.0.1, little-endian hex
  EXPECT_EQ(http_status(port, "/healthz"), 200);
  // Ready once frames flow (503 before the first one).
  ASSERT_TRUE(sub.poll_until([&] { return http_status(port, "/readyz") == 200; })) << server.log();
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait_exit(), 0) << server.log();
}

// The frame loop reads these every frame: an entity Cyclone no longer knows
// gives zeros (logged), never an exception that would end the stream.
TEST(DdsStatusReads, AFailedStatusReadIsZerosNotAnException) {
  dds::Participant participant = dds::Participant::create(loopback_participant(125)).value();
  dds::Reader reader = dds::Reader::create(participant, proto::kControlTopic).value();
  dds::Writer writer = dds::Writer::create(participant, proto::kStreamTopic).value();
  ASSERT_EQ(dds_delete(participant.handle()), 0);  // the reader and writer go with it
  dds_sample_lost_status_t cyclone_says{};
  ASSERT_LT(dds_get_sample_lost_status(reader.handle(), &cyclone_says), 0);  // the read does fail
  dds::ReaderRefusals refused{1, 1};
  EXPECT_NO_THROW(refused = reader.refused());
  EXPECT_EQ(refused.rejected, 0u);
  EXPECT_EQ(refused.lost, 0u);
  EXPECT_NO_THROW(EXPECT_EQ(reader.matched_writers(), 0u));
  EXPECT_NO_THROW(EXPECT_EQ(writer.matched_readers(), 0u));
}

TEST(ServerProcess, BadInputExitsTwoWithOneErrorLine) {
  const auto dir = scratch_dir();
  const std::vector<std::vector<std::string>> cases = {
      {"--rate-hz", "0"},
      {"--no-such-flag"},
      {"--pv-fit", (dir / "missing.json").string()},
      {"--pv-fit", testing::write_file(dir / "bad.json", "{").string()},
      {"--mesh", "builtin:5"},
  };
  int n = 0;
  for (const auto& args : cases) {
    ServerProcess server(args, dir / ("bad" + std::to_string(n++) + ".log"));
    EXPECT_EQ(server.wait_exit(), 2) << args.front() << ": " << server.log();
    const std::string log = server.log();
    EXPECT_NE(log.find("lungstream-server: error: "), std::string::npos) << log;
  }
  ServerProcess help({"--help"}, dir / "help.log");
  EXPECT_EQ(help.wait_exit(), 0);
}

}  // namespace
}  // namespace lungstream::server
