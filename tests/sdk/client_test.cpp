// The client over real Cyclone DDS (loopback profile, a domain per test): a
// publisher in this process plays the server with coded frames, the client
// follows, verifies and recovers.
#include <gtest/gtest.h>

#include <mutex>
#include <random>
#include <thread>

#include "publisher.h"

namespace lungstream::sdk {
namespace {

using namespace std::chrono_literals;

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
  ASSERT_TRUE(eventually([&] { return client->stream()->breathing.breaths_per_min == 20.0; }));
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
  const auto found = discover_streams({216, {}, 3s}).value();
  std::vector<std::string> ids;
  for (const auto& s : found) ids.push_back(s.stream_id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"left", "right"}));
}

TEST(Discovery, MaxStreamsIsBounded) {
  for (const std::size_t max : {std::size_t{0}, kMaxDiscoveredStreams + 1})
    EXPECT_EQ(discover_streams({216, {}, 0s, max}).error().code, ErrorCode::invalid_argument)
        << max;
}

}  // namespace
}  // namespace lungstream::sdk
