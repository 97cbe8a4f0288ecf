// Control handling against friendly and hostile messages. Labelled
// `untrusted`: CI runs it again under ASan and UBSan.
#include "control.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>
#include <vector>

#include "lungstream/proto/proto.h"

namespace lungstream::server {
namespace {

constexpr const char* kStream = "lung";

std::vector<std::uint8_t> bytes_of(const v1::Control& control) {
  std::vector<std::uint8_t> out(control.ByteSizeLong());
  control.SerializeToArray(out.data(), static_cast<int>(out.size()));
  return out;
}

v1::Control keyframe_request(const std::string& stream = kStream, std::uint64_t request_seq = 1) {
  v1::Control c;
  c.set_stream_id(stream);
  c.set_protocol_version(proto::kProtocolVersion);
  c.set_client_id("test-client");
  c.set_request_seq(request_seq);
  c.mutable_keyframe_request()->set_reason(v1::KeyframeRequest::REASON_LATE_JOIN);
  return c;
}

v1::Control breathing_change(double breaths_per_min) {
  v1::Control c = keyframe_request();
  c.mutable_breathing_change()->set_breaths_per_min(breaths_per_min);
  return c;
}

Breathing normal() { return {pv::Patient{}, "normal"}; }

// Each message a new request_seq (as a real client sends them) unless the
// test says otherwise; breathing changes on their own topic.
void send(ControlHandler& handler, v1::Control control, const std::string& envelope = kStream,
          std::uint32_t version = proto::kProtocolVersion) {
  static std::uint64_t next_seq = 1000;
  control.set_request_seq(++next_seq);
  const ControlTopic topic =
      control.has_breathing_change() ? ControlTopic::breathing_control : ControlTopic::control;
  handler.handle(topic, envelope, version, bytes_of(control));
}

TEST(ControlHandler, KeyframeRequestsAreCoalescedIntoOneForcedKeyframe) {
  ControlHandler handler(kStream, false, normal());
  EXPECT_FALSE(handler.take_keyframe_request());
  for (std::uint64_t i = 1; i <= 5; ++i) send(handler, keyframe_request(kStream, i));
  EXPECT_TRUE(handler.take_keyframe_request());
  EXPECT_FALSE(handler.take_keyframe_request());  // honoured once
  EXPECT_EQ(handler.counters().keyframe_requests, 5u);
  EXPECT_EQ(handler.counters().rejected, 0u);
  send(handler, keyframe_request(kStream, 6));
  EXPECT_TRUE(handler.take_keyframe_request());
}

TEST(ControlHandler, AnotherStreamsMessagesAreIgnoredSilently) {
  ControlHandler handler(kStream, true, normal());
  send(handler, keyframe_request("right-lung"), "right-lung");
  send(handler, breathing_change(20), "right-lung");
  EXPECT_FALSE(handler.take_keyframe_request());
  EXPECT_FALSE(handler.take_breathing_change());
  EXPECT_EQ(handler.counters().other_streams, 2u);
  EXPECT_EQ(handler.counters().received, 0u);
  EXPECT_EQ(handler.counters().rejected, 0u);
}

TEST(ControlHandler, WrongVersionsAndStreamIdsAreRejected) {
  ControlHandler handler(kStream, false, normal());
  send(handler, keyframe_request(), kStream, proto::kProtocolVersion + 1);  // envelope version
  v1::Control old = keyframe_request();
  old.set_protocol_version(0);
  send(handler, old);                             // payload version
  send(handler, keyframe_request("right-lung"));  // our envelope, another stream's payload
  v1::Control empty = keyframe_request();
  empty.clear_keyframe_request();
  send(handler, empty);  // no request at all
  EXPECT_FALSE(handler.take_keyframe_request());
  EXPECT_EQ(handler.counters().received, 4u);
  EXPECT_EQ(handler.counters().rejected, 4u);
}

TEST(ControlHandler, AbsurdSizesAreRejectedUnparsed) {
  ControlHandler handler(kStream, false, normal());
  std::vector<std::uint8_t> huge = bytes_of(keyframe_request());
  huge.resize(kMaxControlBytes + 1, 0);
  handler.handle(ControlTopic::control, kStream, proto::kProtocolVersion, huge);
  handler.handle(ControlTopic::control, kStream, proto::kProtocolVersion, std::vector<std::uint8_t>(8 << 20, 0xff));
  EXPECT_EQ(handler.counters().rejected, 2u);
  EXPECT_FALSE(handler.take_keyframe_request());
}

TEST(ControlHandler, RandomBytesAreRejectedAndNeverCrash) {
  ControlHandler handler(kStream, true, normal());
  std::mt19937 random(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> length(0, 600);
  for (int i = 0; i < 3000; ++i) {
    std::vector<std::uint8_t> payload(length(random));
    for (auto& b : payload) b = static_cast<std::uint8_t>(byte(random));
    handler.handle(ControlTopic::control, kStream, proto::kProtocolVersion, payload);
  }
  EXPECT_EQ(handler.counters().received, 3000u);
  EXPECT_EQ(handler.counters().rejected, 3000u);
  EXPECT_FALSE(handler.take_keyframe_request());
  EXPECT_FALSE(handler.take_breathing_change());
}

TEST(ControlHandler, EveryTruncationAndBitFlipOfAValidMessageIsHandled) {
  const std::vector<std::uint8_t> good = bytes_of(breathing_change(18));
  ControlHandler handler(kStream, true, normal());
  for (std::size_t n = 0; n < good.size(); ++n)
    handler.handle(ControlTopic::breathing_control, kStream, proto::kProtocolVersion,
                   std::span(good.data(), n));
  for (std::size_t i = 0; i < good.size() * 8; ++i) {
    std::vector<std::uint8_t> flipped = good;
    flipped[i / 8] = static_cast<std::uint8_t>(flipped[i / 8] ^ (1u << (i % 8)));
    handler.handle(ControlTopic::breathing_control, kStream, proto::kProtocolVersion, flipped);
  }
  const ControlCounters c = handler.counters();
  EXPECT_EQ(c.received, good.size() * 9);
  EXPECT_EQ(c.received, c.rejected + c.keyframe_requests + c.breathing_changes);
}

TEST(ControlHandler, BreathingChangesAreRefusedUnlessAllowed) {
  ControlHandler handler(kStream, false, normal());
  send(handler, breathing_change(20));
  EXPECT_FALSE(handler.take_breathing_change());
  EXPECT_EQ(handler.counters().rejected, 1u);
  EXPECT_DOUBLE_EQ(handler.breathing().patient.pattern.breaths_per_min, 15.0);
}

TEST(ControlHandler, AllowedBreathingChangesAreValidated) {
  ControlHandler handler(kStream, true, normal());
  send(handler, breathing_change(20));
  auto change = handler.take_breathing_change();
  ASSERT_TRUE(change);
  EXPECT_DOUBLE_EQ(change->patient.pattern.breaths_per_min, 20.0);
  EXPECT_EQ(change->preset, "");
  EXPECT_FALSE(handler.take_breathing_change());
  EXPECT_EQ(handler.counters().breathing_changes, 1u);

  for (const double bad : {0.0, -5.0, 1000.0, std::nan(""), HUGE_VAL})
    send(handler, breathing_change(bad));
  v1::Control tidal = breathing_change(20);
  tidal.mutable_breathing_change()->clear_breaths_per_min();
  tidal.mutable_breathing_change()->set_tidal_volume_ml(-100);
  send(handler, tidal);
  v1::Control preset = keyframe_request();
  preset.mutable_breathing_change()->set_preset("asthmatic");
  send(handler, preset);
  v1::Control nothing = keyframe_request();
  nothing.mutable_breathing_change();
  send(handler, nothing);
  EXPECT_FALSE(handler.take_breathing_change());
  EXPECT_EQ(handler.counters().rejected, 8u);
  EXPECT_DOUBLE_EQ(handler.breathing().patient.pattern.breaths_per_min, 20.0);
}

TEST(ControlHandler, TheServersOwnCheckCanRefuseAChange) {
  ControlHandler handler(kStream, true, normal(), [](const Breathing& b) -> Status {
    if (b.patient.pv.tidal_ml > 1000) return invalid_argument("beyond this mesh");
    return Ok{};
  });
  v1::Control big = keyframe_request();
  big.mutable_breathing_change()->set_tidal_volume_ml(1500);
  send(handler, big);
  EXPECT_FALSE(handler.take_breathing_change());
  EXPECT_EQ(handler.counters().rejected, 1u);
}

v1::Control from(const std::string& client, std::uint64_t request_seq, v1::Control c = keyframe_request()) {
  c.set_client_id(client);
  c.set_request_seq(request_seq);
  return c;
}

void deliver(ControlHandler& handler, ControlTopic topic, const v1::Control& c,
             ControlHandler::Clock::time_point now, std::uint64_t writer = 1) {
  handler.handle(topic, kStream, proto::kProtocolVersion, bytes_of(c), writer, now);
}

TEST(ControlHandler, ARepeatedRequestSeqIsADuplicateUntilTheWriterChanges) {
  ControlHandler handler(kStream, false, normal());
  const auto now = ControlHandler::Clock::now();
  deliver(handler, ControlTopic::control, from("a", 5), now);
  deliver(handler, ControlTopic::control, from("a", 5), now);  // delivered twice
  deliver(handler, ControlTopic::control, from("a", 4), now);  // older
  EXPECT_EQ(handler.counters().keyframe_requests, 1u);
  EXPECT_EQ(handler.counters().duplicates, 2u);
  // A restarted client (a new DDS writer) counts from 1 again.
  deliver(handler, ControlTopic::control, from("a", 1), now, /*writer=*/2);
  EXPECT_EQ(handler.counters().keyframe_requests, 2u);
}

TEST(ControlHandler, AFloodingClientIsRateLimitedAndNeverStarvesAnother) {
  ControlLimits limits;
  ControlHandler handler(kStream, false, normal(), {}, limits);
  auto now = ControlHandler::Clock::now();
  std::uint64_t flood_seq = 0, quiet_seq = 0, quiet_sent = 0;
  for (int tick = 0; tick < 100; ++tick) {  // 10 s in 100 ms steps
    for (int i = 0; i < 1000; ++i) deliver(handler, ControlTopic::control, from("flood", ++flood_seq), now, 1);
    if (tick % 5 == 0) {
      deliver(handler, ControlTopic::control, from("quiet", ++quiet_seq), now, 2);
      ++quiet_sent;
    }
    now += std::chrono::milliseconds(100);
  }
  std::map<std::string, ClientControlCounts> clients;
  for (const ClientControlCounts& c : handler.clients()) clients[c.client_id] = c;
  EXPECT_EQ(clients["quiet"].accepted, quiet_sent);
  EXPECT_EQ(clients["quiet"].rate_limited, 0u);
  // The flood gets its own budget: the burst and the rate over 10 s.
  EXPECT_LE(clients["flood"].accepted, limits.client_burst + limits.client_rate_per_s * 10 + 1);
  EXPECT_GT(handler.counters().rate_limited, 90000u);
}

TEST(ControlHandler, AFlooderRotatingClientIdsIsStillRateLimited) {
  ControlLimits limits;
  ControlHandler handler(kStream, false, normal(), {}, limits);
  auto now = ControlHandler::Clock::now();
  std::uint64_t quiet_seq = 0;
  for (int round = 0; round < 50; ++round) {  // 25 s
    for (int i = 0; i < 2000; ++i)  // a new client_id each time, one writer
      deliver(handler, ControlTopic::control,
              from("key-" + std::to_string(round * 2000 + i), static_cast<std::uint64_t>(round * 2000 + i + 1)), now, 3);
    deliver(handler, ControlTopic::control, from("quiet", ++quiet_seq), now, 4);
    now += std::chrono::milliseconds(500);
  }
  std::map<std::uint64_t, ClientControlCounts> writers;
  for (const ClientControlCounts& c : handler.clients()) writers[c.writer] = c;
  EXPECT_LE(writers[3].accepted, limits.client_burst + limits.client_rate_per_s * 25 + 1);
  EXPECT_GT(writers[3].rate_limited, 99000u);
  EXPECT_EQ(writers[4].accepted, quiet_seq);
  EXPECT_LE(handler.counters().clients, 2u);
}

TEST(ControlHandler, ASpooferUsingAVictimsClientIdDoesNotDrainTheVictim) {
  ControlHandler handler(kStream, false, normal());
  auto now = ControlHandler::Clock::now();
  std::uint64_t victim_seq = 0;
  for (int tick = 0; tick < 20; ++tick) {
    // The spoofer, another writer: the victim's id, and seqs far ahead of its.
    for (int i = 0; i < 500; ++i)
      deliver(handler, ControlTopic::control, from("victim", static_cast<std::uint64_t>(1'000'000 + tick * 500 + i)), now, 7);
    deliver(handler, ControlTopic::control, from("victim", ++victim_seq), now, 1);
    now += std::chrono::milliseconds(500);
  }
  std::map<std::uint64_t, ClientControlCounts> writers;
  for (const ClientControlCounts& c : handler.clients()) writers[c.writer] = c;
  EXPECT_EQ(writers[1].accepted, victim_seq);
  EXPECT_EQ(writers[1].rate_limited + writers[1].duplicates, 0u);
  EXPECT_GT(writers[7].rate_limited, 9000u);
}

TEST(ControlHandler, NewWritersAtAnyRateKeepTheTableBoundedAndTheTotalRateHolds) {
  ControlLimits limits;
  limits.max_clients = 64;
  ControlHandler handler(kStream, false, normal(), {}, limits);
  auto now = ControlHandler::Clock::now();
  std::uint64_t writer = 100;
  for (int round = 0; round < 50; ++round) {  // 25 s, a fresh writer per message
    for (int i = 0; i < 2000; ++i) deliver(handler, ControlTopic::control, from("new", 1), now, ++writer);
    now += std::chrono::milliseconds(500);
  }
  const ControlCounters c = handler.counters();
  EXPECT_LE(c.clients, 64u);
  EXPECT_GE(c.clients_evicted, 100000u - 64u);
  EXPECT_LE(c.keyframe_requests, limits.total_burst + limits.total_rate_per_s * 25 + 1);
  EXPECT_EQ(c.total_rate_limited, 100000u - c.keyframe_requests);
}

TEST(ControlHandler, ForcedKeyframesAreRateLimitedInTotalButARequestIsNeverLost) {
  ControlLimits limits;
  limits.keyframe_rate_per_s = 2;
  limits.keyframe_burst = 1;
  ControlHandler handler(kStream, false, normal(), {}, limits);
  auto now = ControlHandler::Clock::now();
  deliver(handler, ControlTopic::control, from("a", 1), now);
  EXPECT_TRUE(handler.take_keyframe_request(now));
  deliver(handler, ControlTopic::control, from("b", 1), now, /*writer=*/2);
  EXPECT_FALSE(handler.take_keyframe_request(now));  // no token yet: it waits
  now += std::chrono::milliseconds(600);
  EXPECT_TRUE(handler.take_keyframe_request(now));
  EXPECT_FALSE(handler.take_keyframe_request(now));
}

TEST(ControlHandler, ABreathingChangeOnTheControlTopicIsRefusedEvenWhenAllowed) {
  ControlHandler handler(kStream, true, normal());
  v1::Control change = from("operator", 1, breathing_change(20));
  deliver(handler, ControlTopic::control, change, ControlHandler::Clock::now());
  EXPECT_FALSE(handler.take_breathing_change());
  EXPECT_EQ(handler.counters().breathing_on_control, 1u);
  EXPECT_EQ(handler.counters().rejected, 1u);
}

TEST(ControlHandler, BreathingChangesAreAppliedAtMostOncePerIntervalTheNewestWinning) {
  ControlLimits limits;
  limits.breathing_interval = std::chrono::seconds(1);
  limits.client_burst = 100;
  ControlHandler handler(kStream, true, normal(), {}, limits);
  auto now = ControlHandler::Clock::now();
  deliver(handler, ControlTopic::breathing_control, from("operator", 1, breathing_change(16)), now);
  ASSERT_TRUE(handler.take_breathing_change(now));
  for (std::uint64_t i = 0; i < 30; ++i)
    deliver(handler, ControlTopic::breathing_control,
            from("operator", 2 + i, breathing_change(10 + static_cast<double>(i % 10))), now);
  EXPECT_FALSE(handler.take_breathing_change(now));  // inside the interval
  now += std::chrono::milliseconds(1000);
  auto change = handler.take_breathing_change(now);
  ASSERT_TRUE(change);
  EXPECT_DOUBLE_EQ(change->patient.pattern.breaths_per_min, 19.0);  // the newest
  EXPECT_FALSE(handler.take_breathing_change(now + std::chrono::seconds(5)));
  EXPECT_EQ(handler.counters().breathing_applied, 2u);
  EXPECT_EQ(handler.counters().breathing_coalesced, 29u);
}

TEST(ApplyBreathingChange, APresetReplacesThePatientAndNamesIt) {
  v1::BreathingChange change;
  change.set_preset("obstructive");
  auto next = apply_breathing_change(normal(), change);
  ASSERT_TRUE(next) << next.error().message;
  EXPECT_EQ(next->preset, "obstructive");
  EXPECT_DOUBLE_EQ(next->patient.pv.frc_ml, pv::find_preset("obstructive")->pv.frc_ml);
  change.set_inspiratory_expiratory_ratio(0.25);  // I:E 1:4
  next = apply_breathing_change(normal(), change);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->preset, "");
  EXPECT_DOUBLE_EQ(next->patient.pattern.inspiratory_ratio / next->patient.pattern.expiratory_ratio,
                   0.25);
}

}  // namespace
}  // namespace lungstream::server
