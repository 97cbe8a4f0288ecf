// Control handling against friendly and hostile messages. Labelled
// `untrusted`: CI runs it again under ASan and UBSan.
#include "control.h"

#include <gtest/gtest.h>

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

void send(ControlHandler& handler, const v1::Control& control,
          const std::string& envelope = kStream, std::uint32_t version = proto::kProtocolVersion) {
  handler.handle(envelope, version, bytes_of(control));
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
  handler.handle(kStream, proto::kProtocolVersion, huge);
  handler.handle(kStream, proto::kProtocolVersion, std::vector<std::uint8_t>(8 << 20, 0xff));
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
    handler.handle(kStream, proto::kProtocolVersion, payload);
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
    handler.handle(kStream, proto::kProtocolVersion, std::span(good.data(), n));
  for (std::size_t i = 0; i < good.size() * 8; ++i) {
    std::vector<std::uint8_t> flipped = good;
    flipped[i / 8] = static_cast<std::uint8_t>(flipped[i / 8] ^ (1u << (i % 8)));
    handler.handle(kStream, proto::kProtocolVersion, flipped);
  }
  const ControlCounters& c = handler.counters();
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
