// Which server a client follows: two servers that claim one stream id are
// told apart by their DDS participant, not mistaken for a restart; the
// second takes over only once the first is stale or gone, as a new
// generation whose frames never pair with the old topology.
#include <gtest/gtest.h>

#include <mutex>
#include <optional>

#include "publisher.h"

namespace lungstream::sdk {
namespace {

class ServerIdentity : public ::testing::Test {
 protected:
  void SetUp() override { setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1); }
};

// The state changes a client reported, in order.
struct Events {
  std::mutex mutex;
  std::vector<StateEvent> seen;
  void record(const StateEvent& e) {
    const std::lock_guard lock(mutex);
    seen.push_back(e);
  }
  bool saw(ConnectionState s, std::uint64_t generation) {
    const std::lock_guard lock(mutex);
    for (const StateEvent& e : seen)
      if (e.state == s && e.generation == generation) return true;
    return false;
  }
};

TEST_F(ServerIdentity, ASecondServerClaimingTheStreamIsIgnoredWhileTheFirstIsLive) {
  std::optional<Publisher> first;
  first.emplace(200, "lung", 100);
  Events events;  // before the client: its worker writes here
  // Long timeouts: only the first server leaving (not a slow machine making
  // it look stale) may hand the stream to the second.
  ClientOptions o = options_for(200);
  o.stale_after = std::chrono::seconds(60);
  o.lost_after = std::chrono::seconds(120);
  auto client = Client::create(o).value();
  client->on_state([&](const StateEvent& e) { events.record(e); });
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  run_frames(*first, 12);
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::following; }));
  const std::string first_server = client->stream()->server_id;
  EXPECT_EQ(first_server.size(), 32u);

  Publisher second(200, "lung", 200);  // the same stream id, another process's participant
  for (int k = 0; k < 20; ++k) {
    first->step();
    second.step();
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(eventually([&] { return client->stats().foreign_samples >= 10; }));
  EXPECT_EQ(client->stats().stream_changes, 1u);
  EXPECT_EQ(client->stream()->generation, 1u);
  EXPECT_EQ(client->stream()->server_id, first_server);
  EXPECT_EQ(client->stream()->stream_start_time_ns, 100);
  EXPECT_EQ(client->stats().checksum_failures, 0u);
  EXPECT_EQ(client->latest()->generation, 1u);

  // The first server goes: the second takes over as generation 2.
  first.reset();
  ASSERT_TRUE(eventually([&] { return client->stats().stream_changes == 2; }));
  EXPECT_EQ(client->stream()->generation, 2u);
  EXPECT_EQ(client->stream()->stream_start_time_ns, 200);
  EXPECT_NE(client->stream()->server_id, first_server);
  run_frames(second, 15);
  ASSERT_TRUE(eventually([&] {
    const auto f = client->latest();
    return f != nullptr && f->generation == 2 && client->state() == ConnectionState::following;
  }));
  const auto f = client->latest();
  EXPECT_EQ(f->stream->generation, 2u);  // positions and topology of one generation
  EXPECT_EQ(f->stream->server_id, client->stream()->server_id);
  EXPECT_TRUE(events.saw(ConnectionState::restarted, 2));
  EXPECT_TRUE(events.saw(ConnectionState::following, 2));
  EXPECT_EQ(client->stats().checksum_failures, 0u);
}

TEST_F(ServerIdentity, DiscoveryListsEachServerOfAStreamIdWithItsFiducials) {
  Publisher a(201, "lung", 1), b(201, "lung", 2);
  const auto found = discover_streams({201, {}, std::chrono::seconds(3)}).value();
  ASSERT_EQ(found.size(), 2u);
  EXPECT_NE(found[0].server_id, found[1].server_id);
  for (const StreamSummary& s : found) {
    EXPECT_EQ(s.stream_id, "lung");
    EXPECT_EQ(s.vertex_count, Publisher::kVertices);
    EXPECT_GT(s.grid.step_mm, 0.0);
    ASSERT_EQ(s.fiducials.size(), 1u);
    EXPECT_EQ(s.fiducials[0].name, "apex_left");
    EXPECT_EQ(s.fiducials[0].position_mm[2], 120.0);
    EXPECT_EQ(s.breathing.breaths_per_min, 15.0);
  }
}

TEST_F(ServerIdentity, AStreamThatStopsIsStaleThenFollowedAgain) {
  Publisher p(202, "lung");
  ClientOptions o = options_for(202);
  o.stale_after = std::chrono::milliseconds(200);
  Events events;
  auto client = Client::create(o).value();
  client->on_state([&](const StateEvent& e) { events.record(e); });
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  run_frames(p, 10);
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::following; }));
  // No frames: stale after 200 ms, though the server is still there.
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::stale; }));
  EXPECT_GE(client->stats().stale_periods, 1u);
  run_frames(p, 5);
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::following; }));
  EXPECT_TRUE(events.saw(ConnectionState::stale, 1));
  EXPECT_EQ(client->stats().stream_changes, 1u);
}

TEST_F(ServerIdentity, AServerThatLeavesIsLost) {
  std::optional<Publisher> p;
  p.emplace(203, "lung");
  // Long timeouts: only the writers leaving can make it lost in time.
  ClientOptions o = options_for(203);
  o.stale_after = std::chrono::seconds(60);
  o.lost_after = std::chrono::seconds(120);
  auto client = Client::create(o).value();
  ASSERT_TRUE(eventually([&] { return client->stream() != nullptr; }));
  run_frames(*p, 10);
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::following; }));
  p.reset();  // its participant leaves the domain
  ASSERT_TRUE(eventually([&] { return client->state() == ConnectionState::lost; }));
}

}  // namespace
}  // namespace lungstream::sdk
