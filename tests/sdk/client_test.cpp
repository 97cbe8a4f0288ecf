// The client over real Cyclone DDS (loopback profile, a domain per test): a
// publisher in this process plays the server with coded frames, the client
// follows, verifies and recovers.
#include <gtest/gtest.h>

#include <mutex>
#include <random>
#include <thread>

#include "lungstream/proto/stream_codec.h"
#include "lungstream/sdk/client.h"
#include "lungstream/sdk/lungstream_sdk.h"

namespace lungstream::sdk {
namespace {

using namespace std::chrono_literals;

std::string loopback_config() { return std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE; }

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// A server in miniature: StreamInfo once, then frames with a keyframe every
// ten, each predicted from the one before; answers keyframe requests.
class Publisher {
 public:
  static constexpr std::uint32_t kVertices = 500;

  Publisher(std::uint32_t domain, std::string id, std::int64_t start_ns = 1)
      : participant_(dds::Participant::create({domain, {}}).value()),
        stream_(dds::Writer::create(participant_, proto::kStreamTopic).value()),
        keyframes_(dds::Writer::create(participant_, proto::kKeyframeTopic).value()),
        frames_(dds::Writer::create(participant_, proto::kFrameTopic).value()),
        control_(dds::Reader::create(participant_, proto::kControlTopic).value()),
        id_(std::move(id)),
        encoder_(id_, kVertices, nullptr),
        q_(3 * kVertices) {
    for (std::uint32_t t = 0; t + 2 < kVertices; ++t) indices_.insert(indices_.end(), {t, t + 1, t + 2});
    proto::StreamSetup setup;
    setup.stream_id = id_;
    setup.vertex_count = kVertices;
    setup.indices = indices_;
    v1::StreamInfo info = proto::describe_stream(setup).value();
    info.set_stream_start_time_ns(start_ns);
    info_bytes_ = info.SerializeAsString();
    EXPECT_TRUE(stream_.write(id_, 0, bytes_of(info_bytes_)));
  }

  // Publishes frame `seq_`; `drop` skips the write (a lost frame).
  void step(bool drop = false) {
    control_.take([&](const dds::EnvelopeView& e) {
      if (auto c = proto::parse_control(e.payload, id_); c && c->has_keyframe_request()) {
        ++requests_;
      }
    });
    for (auto& v : q_) v += static_cast<std::int32_t>(rng_() % 7) - 3;
    const bool key = seq_ % 10 == 0 || requests_ > answered_;
    if (requests_ > answered_) answered_ = requests_;
    v1::Frame f = key ? encoder_.encode(seq_, q_).value() : encoder_.encode(seq_, q_, previous_, seq_ - 1).value();
    f.set_server_time_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count());
    f.set_volume_ml(2400.0 + static_cast<double>(seq_));
    const std::string bytes = f.SerializeAsString();
    if (!drop) {
      EXPECT_TRUE((key ? keyframes_ : frames_).write(id_, seq_, bytes_of(bytes)));
    }
    previous_ = q_;
    ++seq_;
  }

  // The StreamInfo again with another breathing rate, as a server does after
  // a breathing change.
  void republish(double breaths_per_min) {
    v1::StreamInfo info;
    ASSERT_TRUE(info.ParseFromString(info_bytes_));
    info.mutable_breathing()->set_breaths_per_min(breaths_per_min);
    info_bytes_ = info.SerializeAsString();
    EXPECT_TRUE(stream_.write(id_, 1, bytes_of(info_bytes_)));
  }

  dds::Writer& stream_writer() { return stream_; }
  dds::Writer& frame_writer() { return frames_; }
  std::uint64_t requests() const { return requests_; }
  std::uint64_t seq() const { return seq_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }

 private:
  dds::Participant participant_;
  dds::Writer stream_, keyframes_, frames_;
  dds::Reader control_;
  std::string id_;
  proto::StreamEncoder encoder_;
  std::vector<std::uint32_t> indices_;
  std::vector<std::int32_t> q_, previous_;
  std::string info_bytes_;
  std::mt19937 rng_{3};
  std::uint64_t seq_ = 0, requests_ = 0, answered_ = 0;
};

// Triangles with their smallest corner first: the index codec may rotate
// the corners of a triangle (winding kept).
std::vector<std::uint32_t> canonical(std::vector<std::uint32_t> indices) {
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const auto first = indices.begin() + static_cast<std::ptrdiff_t>(t);
    std::rotate(first, std::min_element(first, first + 3), first + 3);
  }
  return indices;
}

ClientOptions options_for(std::uint32_t domain, std::string id = "lung") {
  ClientOptions o;
  o.domain = domain;
  o.stream_id = std::move(id);
  return o;
}

// Polls until `done` or a generous deadline (discovery over loopback takes
// a few hundred milliseconds); returns done().
template <typename Done>
bool eventually(Done done, std::chrono::seconds limit = 20s) {
  // done() is not called again once it held: it may acquire something.
  const auto deadline = std::chrono::steady_clock::now() + limit;
  for (;;) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
}

void run_frames(Publisher& p, int count, int drop_at = -1) {
  for (int k = 0; k < count; ++k) {
    p.step(k == drop_at);
    std::this_thread::sleep_for(5ms);
  }
}

class ClientOverDds : public ::testing::Test {
 protected:
  void SetUp() override { setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1); }
};

TEST_F(ClientOverDds, FollowsAStreamAndVerifiesEveryFrame) {
  Publisher p(211, "lung");
  std::mutex seqs_mutex;  // before the client: its worker writes here
  std::vector<std::uint64_t> seqs;
  auto client = Client::create(options_for(211)).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  client->on_frame([&](const std::shared_ptr<const Frame>& f) {
    const std::lock_guard lock(seqs_mutex);
    seqs.push_back(f->seq);
  });
  run_frames(p, 60);
  ASSERT_TRUE(eventually([&] { return client->stats().frames_verified >= 55; }));
  const Stats s = client->stats();
  EXPECT_EQ(s.checksum_failures, 0u);
  EXPECT_EQ(client->stream()->vertex_count, Publisher::kVertices);
  EXPECT_EQ(canonical(client->stream()->indices), canonical(p.indices()));
  const auto latest = client->latest();
  ASSERT_NE(latest, nullptr);
  EXPECT_EQ(latest->positions_mm.size(), 3u * Publisher::kVertices);
  EXPECT_GT(latest->volume_ml, 2400.0);
  client->on_frame(nullptr);  // returns once no callback runs
  const std::lock_guard lock(seqs_mutex);
  for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_LT(seqs[i - 1], seqs[i]);
}

TEST_F(ClientOverDds, ARepublishedStreamInfoUpdatesTheDescriptionNotTheChain) {
  Publisher p(218, "lung", 500);
  auto client = Client::create(options_for(218)).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  run_frames(p, 5);
  p.republish(20.0);  // a breathing change: same stream, same start time
  run_frames(p, 5);
  ASSERT_TRUE(eventually([&] { return client->stream()->info.breathing().breaths_per_min() == 20.0; }));
  ASSERT_TRUE(eventually([&] { return client->stats().frames_verified >= 10; }));
  EXPECT_EQ(client->stats().stream_changes, 1u);
  EXPECT_EQ(client->stats().gaps, 0u);
}

TEST_F(ClientOverDds, AClientWithItsOwnConfigLeavesTheDomainToTheOthers) {
  Publisher p(219, "lung");
  auto plain = Client::create(options_for(219)).value();
  {
    ClientOptions o = options_for(219);
    o.dds_config = loopback_config();
    auto configured = Client::create(o).value();
    ClientOptions again = o;  // a second config for the same domain is ignored
    auto second = Client::create(again).value();
    run_frames(p, 5);
    ASSERT_TRUE(eventually([&] { return configured->stats().frames_verified >= 5; }));
  }
  const std::uint64_t before = plain->stats().frames_verified;
  run_frames(p, 10);
  ASSERT_TRUE(eventually([&] { return plain->stats().frames_verified >= before + 10; }));
  EXPECT_EQ(plain->stats().internal_errors, 0u);
}

TEST_F(ClientOverDds, ALateJoinerGetsTheStreamInfoAndTheNewestKeyframeAtOnce) {
  Publisher p(212, "lung");
  run_frames(p, 23);  // newest keyframe: 20
  auto client = Client::create(options_for(212)).value();
  ASSERT_TRUE(eventually([&] { return client->latest() != nullptr; }));
  EXPECT_EQ(client->latest()->seq, 20u);
  EXPECT_TRUE(client->latest()->keyframe);
}

TEST_F(ClientOverDds, ALostFrameMakesTheClientAskForAKeyframeAndResume) {
  Publisher p(213, "lung");
  ClientOptions o = options_for(213);
  auto client = Client::create(o).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  run_frames(p, 12);
  ASSERT_TRUE(eventually([&] { return client->stats().frames_verified >= 12; }));
  // Frame 13 is lost; the publisher answers the request with a keyframe
  // before its own cadence (frame 20) would.
  p.step();
  p.step(true);
  for (int k = 0; k < 4 && client->stats().keyframe_requests == 0; ++k) {
    std::this_thread::sleep_for(100ms);
    p.step();
  }
  ASSERT_TRUE(eventually([&] { return client->stats().keyframe_requests > 0; }));
  run_frames(p, 3);
  ASSERT_TRUE(eventually([&] { return p.requests() > 0 && client->stats().gaps == 1; }));
  EXPECT_LT(client->latest()->seq, 20u);  // resumed from the requested keyframe
  EXPECT_EQ(client->stats().checksum_failures, 0u);
}

TEST_F(ClientOverDds, ARestartedServerIsFollowedWithoutRestartingTheClient) {
  auto client = Client::create(options_for(214)).value();
  {
    Publisher p(214, "lung", 100);
    ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
    run_frames(p, 15);
    ASSERT_TRUE(eventually([&] { return client->stats().frames_verified >= 15; }));
  }
  Publisher again(214, "lung", 200);  // seqs start at 0 again
  ASSERT_TRUE(eventually([&] { return client->stats().stream_changes == 2; }));
  const std::uint64_t before = client->stats().frames_verified;
  run_frames(again, 15);
  ASSERT_TRUE(eventually([&] { return client->stats().frames_verified >= before + 14; }));
  EXPECT_EQ(client->stream()->stream_start_time_ns, 200);
}

TEST_F(ClientOverDds, HostileSamplesAreCountedAndTheStreamGoesOn) {
  Publisher p(215, "lung");
  auto client = Client::create(options_for(215)).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  run_frames(p, 5);
  std::mt19937 rng(11);
  std::string junk(3000, '\0');
  for (char& c : junk) c = static_cast<char>(rng());
  v1::StreamInfo absurd;
  absurd.set_stream_id("lung");
  absurd.set_protocol_version(proto::kProtocolVersion);
  absurd.set_vertex_count(4'000'000'000u);
  absurd.set_stream_start_time_ns(999);
  v1::Frame wrong_version;
  wrong_version.set_stream_id("lung");
  wrong_version.set_protocol_version(7);
  const int hostile = 4;
  EXPECT_TRUE(p.frame_writer().write("lung", 1000, bytes_of(junk)));
  EXPECT_TRUE(p.frame_writer().write("lung", 1001, 7, bytes_of(junk)));
  EXPECT_TRUE(p.frame_writer().write("lung", 1002, bytes_of(wrong_version.SerializeAsString())));
  EXPECT_TRUE(p.stream_writer().write("lung", 1, bytes_of(absurd.SerializeAsString())));
  EXPECT_TRUE(p.stream_writer().write("other", 2, bytes_of(junk)));  // another stream's: ignored
  run_frames(p, 20);
  ASSERT_TRUE(eventually([&] { return client->stats().rejected_messages >= hostile; }));
  ASSERT_TRUE(eventually([&] { return client->stats().frames_verified >= 24; }));
  EXPECT_EQ(client->stats().stream_changes, 1u);
  EXPECT_EQ(client->stats().checksum_failures, 0u);
}

TEST_F(ClientOverDds, DiscoverFindsEveryStreamOnTheDomain) {
  Publisher a(216, "left"), b(216, "right");
  const auto found = discover_streams(216, 3s).value();
  std::vector<std::string> ids;
  for (const auto& s : found) ids.push_back(s.stream_id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"left", "right"}));
}

TEST_F(ClientOverDds, TheCApiHandsOutFramesThatOutliveNewerOnes) {
  Publisher p(217, "lung");
  lungstream_client_options o{"lung", 217, nullptr, "c-api-test"};
  lungstream_client* client = nullptr;
  char error[256] = {};
  ASSERT_EQ(lungstream_client_create(&o, &client, error, sizeof error), LUNGSTREAM_OK) << error;
  const std::uint32_t* indices = nullptr;
  std::size_t index_count = 0;
  std::uint32_t vertices = 0;
  ASSERT_TRUE(eventually([&] {
    return lungstream_client_topology(client, &indices, &index_count, &vertices) == LUNGSTREAM_OK;
  }));
  EXPECT_EQ(vertices, Publisher::kVertices);
  EXPECT_EQ(index_count, p.indices().size());
  std::atomic<int> calls{0};
  lungstream_client_set_frame_callback(
      client, [](const lungstream_frame_info*, void* user) { ++*static_cast<std::atomic<int>*>(user); },
      &calls);
  run_frames(p, 10);
  lungstream_frame* frame = nullptr;
  lungstream_frame_info info{};
  ASSERT_TRUE(eventually([&] {
    return lungstream_client_acquire_latest(client, 0, &frame, &info) == LUNGSTREAM_OK;
  }));
  const std::vector<float> held(info.positions_mm, info.positions_mm + 3 * info.vertex_count);
  run_frames(p, 10);
  ASSERT_TRUE(eventually([&] { return calls >= 15; }));
  // The acquired frame did not change under the application.
  EXPECT_TRUE(std::equal(held.begin(), held.end(), info.positions_mm));
  lungstream_frame* newer = nullptr;
  lungstream_frame_info newer_info{};
  EXPECT_EQ(lungstream_client_acquire_latest(client, info.seq, &newer, &newer_info), LUNGSTREAM_OK);
  EXPECT_GT(newer_info.seq, info.seq);
  lungstream_frame* same = nullptr;
  lungstream_frame_info same_info{};
  // Asking with the seq one holds: nothing new until another frame arrives.
  if (lungstream_client_acquire_latest(client, newer_info.seq, &same, &same_info) == LUNGSTREAM_OK) {
    EXPECT_NE(same_info.seq, newer_info.seq);
    lungstream_frame_release(same);
  }
  lungstream_frame_release(newer);
  lungstream_frame_release(frame);
  lungstream_stats stats{};
  EXPECT_EQ(lungstream_client_stats(client, &stats), LUNGSTREAM_OK);
  EXPECT_GE(stats.frames_verified, 15u);
  lungstream_client_destroy(client);
  EXPECT_EQ(lungstream_client_create(nullptr, nullptr, error, sizeof error), LUNGSTREAM_EINVAL);
}

}  // namespace
}  // namespace lungstream::sdk
