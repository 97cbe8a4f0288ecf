// The clock estimate over real Cyclone DDS (loopback, domains 170-174): the
// SDK's ClockSync against the server's TimeResponder on the stream's
// participant, with the client's clock shifted through the clock hook;
// hostile replies and a request flood. Labelled `untrusted`.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

#include "lungstream/sdk/lungstream_sdk.h"
#include "publisher.h"
#include "time_responder.h"

namespace lungstream::sdk {
namespace {

constexpr std::int64_t kMs = 1'000'000;

std::int64_t system_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class ClockOverDds : public ::testing::Test {
 protected:
  void SetUp() override { setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1); }
};

ClientOptions shifted(std::uint32_t domain, std::int64_t shift_ms) {
  ClientOptions o = options_for(domain);
  o.client_id = "headset-" + std::to_string(domain);
  o.clock = [shift_ms] { return system_ns() + shift_ms * kMs; };
  return o;
}

// Waits for a valid estimate after a few refreshes at 1 Hz.
bool settled(const Client& client) {
  return eventually([&] { return client.clock().valid && client.clock().exchanges >= 8; }, 30s);
}

// The client's clock runs 120 ms ahead of the system clock, which is the
// server's: the server's clock reads 120 ms behind the client's.
TEST_F(ClockOverDds, EstimatesAClientClock120MsAheadWithin2Ms) {
  Publisher p(170, "lung");
  auto responder = server::TimeResponder::start(p.participant(), "lung").value();
  auto client = Client::create(shifted(170, 120)).value();
  ASSERT_TRUE(settled(*client));
  const ClockEstimate e = client->clock();
  EXPECT_LT(std::abs(e.offset_ns + 120 * kMs), 2 * kMs) << e.offset_ns;
  EXPECT_GT(e.round_trip_ns, 0);
  // Client and server share this machine's clock: the true offset is -120 ms.
  EXPECT_LE(std::abs(e.offset_ns + 120 * kMs), e.uncertainty_ns);
  EXPECT_EQ(e.replies_refused, 0u);
  const std::int64_t client_now = system_ns() + 120 * kMs;
  EXPECT_LT(std::abs(client->to_server_time(client_now) - system_ns()), 3 * kMs);
  EXPECT_LT(std::abs(client->to_client_time(client->to_server_time(client_now)) - client_now), 1000);
  EXPECT_GT(responder->counters().replied, 0u);
}

std::int64_t c_clock(void* user) {
  return system_ns() + *static_cast<const std::int64_t*>(user) * kMs;
}

// The same through the C API: its clock callback and lungstream_clock_estimate.
TEST_F(ClockOverDds, TheCApiEstimatesAClientClock37MsBehind) {
  Publisher p(171, "lung");
  auto responder = server::TimeResponder::start(p.participant(), "lung").value();
  std::int64_t shift_ms = -37;
  lungstream_client_options o;
  lungstream_client_options_init(&o);
  o.domain = 171;
  const std::string config = loopback_config();
  o.dds_config = config.c_str();
  o.stream_id = "lung";
  o.clock = c_clock;
  o.clock_user = &shift_ms;
  lungstream_client* client = nullptr;
  ASSERT_EQ(lungstream_client_create(&o, &client), LUNGSTREAM_OK) << lungstream_last_error();
  lungstream_clock_estimate e;
  e.struct_size = sizeof e;
  ASSERT_TRUE(eventually([&] {
    e.struct_size = sizeof e;
    return lungstream_client_clock(client, &e) == LUNGSTREAM_OK && e.valid && e.exchanges >= 8;
  }, 30s));
  EXPECT_EQ(e.struct_size, sizeof e);
  EXPECT_LT(std::abs(e.offset_ns - 37 * kMs), 2 * kMs) << e.offset_ns;
  std::int64_t server_ns = 0, back_ns = 0;
  const std::int64_t client_ns = c_clock(&shift_ms);
  ASSERT_EQ(lungstream_client_to_server_time(client, client_ns, &server_ns), LUNGSTREAM_OK);
  ASSERT_EQ(lungstream_client_to_client_time(client, server_ns, &back_ns), LUNGSTREAM_OK);
  EXPECT_LT(std::abs(server_ns - system_ns()), 3 * kMs);
  EXPECT_LT(std::abs(back_ns - client_ns), 1000);
  // A struct from a header older than any version is refused; NULL is an error.
  lungstream_clock_estimate tiny;
  tiny.struct_size = 4;
  EXPECT_EQ(lungstream_client_clock(client, &tiny), LUNGSTREAM_ERROR_STRUCT_SIZE);
  EXPECT_EQ(lungstream_client_clock(client, nullptr), LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(lungstream_client_to_server_time(nullptr, 0, &server_ns),
            LUNGSTREAM_ERROR_INVALID_ARGUMENT);
  lungstream_client_destroy(client);
}

void write_reply(dds::Writer& w, const std::string& client_id, std::uint64_t seq, std::int64_t t1,
                 std::int64_t t2, std::int64_t t3) {
  v1::TimeReply r;
  r.set_stream_id("lung");
  r.set_protocol_version(proto::kProtocolVersion);
  r.set_client_id(client_id);
  r.set_request_seq(seq);
  r.set_client_send_ns(t1);
  r.set_server_receive_ns(t2);
  r.set_server_send_ns(t3);
  EXPECT_TRUE(w.write(client_id, seq, bytes_of(r.SerializeAsString())));
}

// Replies from an impostor, to requests never sent, with times out of order
// or a day off: each refused and counted, the estimate as it was.
TEST_F(ClockOverDds, HostileRepliesAreRefusedAndChangeNothing) {
  Publisher p(172, "lung");
  auto responder = server::TimeResponder::start(p.participant(), "lung").value();
  ClientOptions o = shifted(172, 0);
  auto client = Client::create(o).value();
  ASSERT_TRUE(settled(*client));
  const ClockEstimate before = client->clock();
  auto impostor_participant = dds::Participant::create({172, {}, {}}).value();
  auto impostor = dds::Writer::create(impostor_participant, proto::kTimeReplyTopic).value();
  auto server_side = dds::Writer::create(p.participant(), proto::kTimeReplyTopic).value();
  const std::int64_t day = 86'400'000 * kMs;
  ASSERT_TRUE(eventually([&] {
    const std::int64_t now = system_ns();
    // Every plausible outstanding seq, a day ahead, from another participant.
    for (std::uint64_t seq = before.exchanges; seq < before.exchanges + 20; ++seq)
      write_reply(impostor, o.client_id, seq, 0, now + day, now + day);
    write_reply(server_side, o.client_id, 1u << 30, now, now, now);  // never requested
    write_reply(server_side, o.client_id, 1, now, now + kMs, now);   // answered, t3 < t2
    return client->clock().replies_refused >= 22;
  }));
  const ClockEstimate after = client->clock();
  EXPECT_EQ(after.clock_jumps, 0u);
  EXPECT_LT(std::abs(after.offset_ns - before.offset_ns), 2 * kMs);
  EXPECT_LT(std::abs(after.offset_ns), 2 * kMs);
  EXPECT_TRUE(after.valid);
}

// One writer sending requests as fast as it can gets at most its bucket's
// burst plus its rate for the time the flood took; the rest is counted.
TEST_F(ClockOverDds, ARequestFloodIsAnsweredAtABoundedRate) {
  Publisher p(173, "lung");
  auto responder = server::TimeResponder::start(p.participant(), "lung").value();
  auto flooder_participant = dds::Participant::create({173, {}, {}}).value();
  auto flooder = dds::Writer::create(flooder_participant, proto::kTimeRequestTopic).value();
  ASSERT_TRUE(eventually([&] { return flooder.matched_readers() > 0; }));
  const auto started = std::chrono::steady_clock::now();
  constexpr int kRequests = 2000;
  for (int i = 1; i <= kRequests; ++i) {
    v1::TimeRequest r;
    r.set_stream_id("lung");
    r.set_protocol_version(proto::kProtocolVersion);
    r.set_client_id("flooder");
    r.set_request_seq(static_cast<std::uint64_t>(i));
    r.set_client_send_ns(system_ns());
    ASSERT_TRUE(flooder.write("lung", static_cast<std::uint64_t>(i), bytes_of(r.SerializeAsString())));
  }
  ASSERT_TRUE(eventually([&] { return responder->counters().rate_limited > 0; }));
  // The received count settles once the thread has taken what arrived.
  ASSERT_TRUE(eventually([&] {
    const std::uint64_t seen = responder->counters().received;
    std::this_thread::sleep_for(300ms);
    return responder->counters().received == seen;
  }));
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const server::TimeCounters c = responder->counters();
  EXPECT_LE(static_cast<double>(c.replied),
            server::TimeAnswers::kPerWriterBurst + server::TimeAnswers::kPerWriterRate * elapsed_s);
  EXPECT_EQ(c.replied + c.rate_limited + c.rejected, c.received);
  EXPECT_GT(c.rate_limited, c.replied);
}

}  // namespace
}  // namespace lungstream::sdk
