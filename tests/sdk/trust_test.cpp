// What a peer on an unsecured domain can try against a client, over real
// Cyclone DDS: an impostor with a complete stream under the server's stream
// id, a replay of a recorded stream, a keyframe far ahead, forged next-seq
// frames, and a StreamInfo that decompresses to millions of indices. In each
// the real stream keeps being followed and verified, and a counter shows
// the rejection.
#include <gtest/gtest.h>
#include <zstd.h>

#include <cstdio>
#include <atomic>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "process.h"
#include "publisher.h"

namespace lungstream::sdk {
namespace {

class Trust : public ::testing::Test {
 protected:
  void SetUp() override { setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1); }
};

// Steps the publisher until the client has verified `more` frames beyond now.
void expect_verifying(Publisher& p, Client& client, std::uint64_t more) {
  const std::uint64_t target = client.stats().frames_verified + more;
  EXPECT_TRUE(eventually([&] {
    p.step();
    std::this_thread::sleep_for(5ms);
    return client.stats().frames_verified >= target;
  })) << "the real stream stopped verifying";
}

TEST_F(Trust, AnImpostorWithACompleteStreamIsNotFollowedWhileTheServerIsThere) {
  Publisher server(226, "lung", 100);
  ClientOptions o = options_for(226);  // the default lost_after
  std::atomic<int> contested_events{0};  // outlives the client and its callback
  auto client = Client::create(o).value();
  client->on_state([&](const StateEvent& e) {
    if (e.contested) ++contested_events;
  });
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(server, *client, 10);
  const std::string server_id = client->stream()->server_id;

  // A newer, complete stream under the same id from another participant,
  // while the server pauses past lost_after (its writers still there).
  Publisher impostor(226, "lung", 200);
  ASSERT_TRUE(eventually([&] {
    impostor.step();
    std::this_thread::sleep_for(5ms);
    return client->stats().rival_stream_infos >= 1 &&
           client->state() == ConnectionState::lost;
  }));
  // The impostor publishes its StreamInfo again after the loss by time.
  impostor.republish(20.0);
  ASSERT_TRUE(eventually([&] {
    impostor.step();
    std::this_thread::sleep_for(5ms);
    return client->stats().rival_stream_infos >= 2 || client->stats().stream_changes > 1;
  }));
  for (int k = 0; k < 20; ++k) {
    impostor.step();
    std::this_thread::sleep_for(5ms);
  }
  expect_verifying(server, *client, 10);
  EXPECT_EQ(client->stats().stream_changes, 1u);
  EXPECT_EQ(client->stream()->server_id, server_id);
  EXPECT_EQ(client->stream()->stream_start_time_ns, 100);
  EXPECT_EQ(client->latest()->generation, 1u);
  EXPECT_GT(client->stats().foreign_samples, 0u);
  EXPECT_TRUE(client->latest()->contested);
  EXPECT_TRUE(contested_events.load() >= 1);
}

TEST_F(Trust, AStartFarInTheFutureIsRefusedSoARealRestartIsFollowed) {
  std::optional<Publisher> server;
  server.emplace(232, "lung", 100);
  auto client = Client::create(options_for(232)).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(*server, *client, 10);
  // Followed, a start at the end of time would make every restart a replay.
  Publisher impostor(232, "lung", std::numeric_limits<std::int64_t>::max());
  ASSERT_TRUE(eventually([&] {
    server->step();
    std::this_thread::sleep_for(5ms);
    return client->stats().rejected_messages >= 1;
  }));
  server.reset();
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::lost; }));
  for (int k = 0; k < 20; ++k) {
    impostor.step();
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(client->stats().stream_changes, 1u);
  Publisher restarted(232, "lung", 300);
  ASSERT_TRUE(eventually([&] { return client->stats().stream_changes == 2; }));
  expect_verifying(restarted, *client, 10);
  EXPECT_EQ(client->stream()->stream_start_time_ns, 300);
  EXPECT_EQ(client->stats().replays_refused, 0u);
}

TEST_F(Trust, InFollowAnyModeAPeersStreamIdsDoNotLockOutARestart) {
  std::optional<Publisher> server;
  server.emplace(80, "lung", 100);
  ClientOptions o = options_for(80, "");
  o.max_stream_ids = 4;
  auto client = Client::create(o).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(*server, *client, 10);
  // A peer holds more stream ids than the readers may keep, on every topic.
  auto peer = dds::Participant::create({80, {}, {}}).value();
  std::vector<dds::Writer> writers;
  for (const proto::TopicSpec* t : {&proto::kStreamTopic, &proto::kKeyframeTopic, &proto::kFrameTopic})
    writers.push_back(dds::Writer::create(peer, *t).value());
  const auto hold_ids = [&] {
    const std::uint8_t junk[16] = {};
    for (dds::Writer& w : writers)
      // Refused (a timeout) where a reader is full: what counts is the client.
      for (int k = 0; k < 16; ++k) (void)w.write("peer-" + std::to_string(k), 1, junk);
  };
  ASSERT_TRUE(eventually([&] { return writers.back().matched_readers() > 0; }));
  hold_ids();
  expect_verifying(*server, *client, 10);
  // The server restarts while the peer keeps its ids.
  server.reset();
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::lost; }));
  hold_ids();
  Publisher restarted(80, "lung", 300);
  ASSERT_TRUE(eventually([&] { return client->stats().stream_changes == 2; }));
  expect_verifying(restarted, *client, 30);
  EXPECT_GT(client->stats().keys_refused, 0u);
}

TEST_F(Trust, AReplayedStreamIsRefusedAndANewerRunIsFollowed) {
  std::optional<Publisher> server;
  server.emplace(227, "lung", 100);
  ClientOptions o = options_for(227);
  o.stale_after = 60s;
  o.lost_after = 120s;  // lost only by the server leaving
  auto client = Client::create(o).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(*server, *client, 10);
  server.reset();
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::lost; }));

  // A recording of an earlier run of the stream, played back complete.
  Publisher replay(227, "lung", 50);
  ASSERT_TRUE(eventually([&] {
    replay.step();
    std::this_thread::sleep_for(5ms);
    return client->stats().replays_refused >= 1;
  }));
  for (int k = 0; k < 20; ++k) {
    replay.step();
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(client->stats().stream_changes, 1u);
  EXPECT_EQ(client->state(), ConnectionState::lost);

  // The server restarted: a newer stream start is followed as generation 2.
  Publisher restarted(227, "lung", 300);
  ASSERT_TRUE(eventually([&] { return client->stats().stream_changes == 2; }));
  expect_verifying(restarted, *client, 10);
  EXPECT_EQ(client->stream()->stream_start_time_ns, 300);
  EXPECT_EQ(client->latest()->generation, 2u);
}

TEST_F(Trust, AFarAheadKeyframeIsDroppedAndTheStreamGoesOn) {
  Publisher server(228, "lung");
  auto client = Client::create(options_for(228)).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(server, *client, 10);
  // A verified keyframe of the stream's own positions, 50000 frames (14
  // minutes at 60 Hz) ahead: followed, it would make every real frame stale.
  server.publish_keyframe_at(server.seq() + 50'000);
  ASSERT_TRUE(eventually([&] { return client->stats().frames_too_far_ahead >= 1; }));
  expect_verifying(server, *client, 20);
  EXPECT_LT(client->latest()->seq, 50'000u);
}

TEST_F(Trust, ForgedNextSeqFramesAt60HzDoNotStarveTheRealOnes) {
  Publisher server(229, "lung");
  auto client = Client::create(options_for(229)).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(server, *client, 10);
  const Stats before = client->stats();
  // Two seconds at 60 Hz: each frame's forgery is published before it.
  for (int k = 0; k < 120; ++k) {
    server.forge_next();
    server.step();
    std::this_thread::sleep_for(16ms);
  }
  ASSERT_TRUE(eventually([&] { return client->latest()->seq + 1 >= server.seq(); }));
  const Stats after = client->stats();
  // Every real frame verified, at most a few lost to the loopback.
  EXPECT_GE(after.frames_verified - before.frames_verified, 110u);
  EXPECT_GT(after.checksum_failures + after.frames_unchained, before.checksum_failures);
}

std::uint64_t status_kib(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind(key, 0) == 0) return std::stoull(line.substr(key.size()));
  return 0;
}
std::uint64_t peak_rss_kib() { return status_kib("VmHWM:"); }
std::uint64_t rss_kib() { return status_kib("VmRSS:"); }

TEST_F(Trust, StreamIdsInventedByAPeerDoNotGrowTheClient) {
  Publisher server(230, "lung");
  auto client = Client::create(options_for(230)).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(server, *client, 10);
  const std::uint64_t before = rss_kib();
  {
    // 100k new stream ids on the frame topic, while the real stream goes on.
    const std::string log = ::testing::TempDir() + "lungstream-key-flood.log";
    lungstream::testing::Process flood =
        lungstream::testing::Process::spawn({LUNGSTREAM_KEY_FLOOD, "230", "100000"}, log);
    ASSERT_TRUE(eventually(
        [&] {
          server.step();
          std::this_thread::sleep_for(5ms);
          return lungstream::testing::read_file(log).find("done") != std::string::npos;
        },
        60s));
    expect_verifying(server, *client, 10);
    const std::uint64_t growth = rss_kib() - std::min(before, rss_kib());
    std::printf("the client grew by %llu KiB over 100000 new stream ids\n",
                static_cast<unsigned long long>(growth));
#if !defined(__SANITIZE_ADDRESS__)
    // ASan's quarantine keeps every freed block resident, so RSS says nothing
    // there; the refused keys below still show the bound.
    EXPECT_LT(growth, 16u * 1024) << "the client grew by " << growth << " KiB";
#endif
    EXPECT_GT(client->stats().keys_refused, 0u);
  }
  expect_verifying(server, *client, 10);
}

// Discovery listens to every stream id: a peer inventing 100k of them on the
// stream topic costs it at most max_streams instances, and the participant
// is deleted at once afterwards while the peer's writer keeps retrying.
TEST_F(Trust, DiscoveryUnderAStreamIdFloodStaysBoundedAndReturns) {
  const std::string log = ::testing::TempDir() + "lungstream-discovery-flood.log";
  lungstream::testing::Process flood =
      lungstream::testing::Process::spawn({LUNGSTREAM_KEY_FLOOD, "81", "100000", "stream"}, log);
  const std::uint64_t before = peak_rss_kib();
  DiscoveryOptions o{81, {}, 1s, 16};
  // Rounds until the flood is over, each a whole discovery (participant made
  // and deleted); the flood's writer matches whichever is there.
  int rounds = 0;
  do {
    auto found = discover_streams(o);
    ASSERT_TRUE(found.ok()) << found.error().message;
    EXPECT_TRUE(found->empty());  // nothing the peer sent is a StreamInfo
    ++rounds;
  } while (lungstream::testing::read_file(log).find("done") == std::string::npos && rounds < 120);
  EXPECT_LT(rounds, 120) << "the flood did not end: " << lungstream::testing::read_file(log);
  // And once more while its writer lives on with its 100k instances.
  ASSERT_TRUE(discover_streams(o).ok());
  const std::uint64_t growth = peak_rss_kib() - std::min(before, peak_rss_kib());
  std::printf("discovery's peak grew by %llu KiB over %d rounds of a 100000 stream id flood\n",
              static_cast<unsigned long long>(growth), rounds);
#if !defined(__SANITIZE_ADDRESS__)
  EXPECT_LT(growth, 32u * 1024) << "discovery grew by " << growth << " KiB";
#endif
}

// A StreamInfo of a few kilobytes whose topology claims 30M triangles (zstd
// of zeros): today's decoder would allocate 360 MB for the indices.
std::string bomb_stream_info() {
  std::vector<std::uint8_t> topology = {codec::kFormatVersion};
  const auto put_u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) topology.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  const std::uint32_t vertices = 1'000'000, triangles = 30'000'000;
  put_u32(vertices);
  put_u32(triangles);
  const std::vector<std::uint8_t> zeros(triangles + 17, 0);
  std::vector<std::uint8_t> z(ZSTD_compressBound(zeros.size()));
  const std::size_t n = ZSTD_compress(z.data(), z.size(), zeros.data(), zeros.size(), 3);
  topology.push_back(1);
  put_u32(static_cast<std::uint32_t>(zeros.size()));
  put_u32(static_cast<std::uint32_t>(n));
  topology.insert(topology.end(), z.begin(), z.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<std::uint32_t> one = {0, 1, 2};
  proto::StreamSetup setup;
  setup.stream_id = "lung";
  setup.vertex_count = 3;
  setup.indices = one;
  v1::StreamInfo info = proto::describe_stream(setup).value();
  info.set_vertex_count(vertices);
  info.set_triangle_count(triangles);
  info.set_topology(topology.data(), topology.size());
  info.set_stream_start_time_ns(7);
  return info.SerializeAsString();
}

TEST_F(Trust, ADecompressionBombStreamInfoCostsNoMemoryAndTheRealStreamIsFollowed) {
  const std::string bomb = bomb_stream_info();
  ASSERT_LT(bomb.size(), 16'000u);
  auto bomber_participant = dds::Participant::create({231, {}, {}}).value();
  auto bomber = dds::Writer::create(bomber_participant, proto::kStreamTopic).value();
  auto client = Client::create(options_for(231)).value();
  const std::uint64_t rss_before = peak_rss_kib();
  ASSERT_TRUE(bomber.write("lung", 0, bytes_of(bomb)));
  ASSERT_TRUE(eventually([&] { return client->stats().rejected_messages >= 1; }));
  EXPECT_EQ(client->stream(), nullptr);
  const std::uint64_t cost = peak_rss_kib() - rss_before;
  std::printf("a %zu-byte StreamInfo claiming 30M triangles raised the peak by %llu KiB\n",
              bomb.size(), static_cast<unsigned long long>(cost));
  EXPECT_LT(cost, 100u * 1024) << "the bomb cost memory";

  Publisher server(231, "lung", 100);
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  expect_verifying(server, *client, 10);
}

}  // namespace
}  // namespace lungstream::sdk
