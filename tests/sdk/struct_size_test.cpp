// The C API's struct_size rule: older callers (smaller structs) keep
// working, newer callers' unknown fields are refused unless unset.
#include "struct_size.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace lungstream::sdk {
namespace {

TEST(StructSize, AnInputOfTheCurrentSizeIsReadWhole) {
  lungstream_client_options in{};
  lungstream_client_options_init(&in);
  in.max_vertices = 1234;
  lungstream_client_options out{};
  lungstream_client_options_init(&out);
  ASSERT_TRUE(copy_in(&in, &out));
  EXPECT_EQ(out.max_vertices, 1234u);
  EXPECT_EQ(out.struct_size, sizeof out);
}

TEST(StructSize, AnOlderCallersOptionsLeaveTheLaterFieldsAtTheirDefaults) {
  // A caller built against 0.2, whose struct ends before security_dir.
  std::vector<unsigned char> bytes(sizeof(lungstream_client_options), 0xEE);
  auto* in = reinterpret_cast<lungstream_client_options*>(bytes.data());
  std::fill(bytes.begin(), bytes.begin() + offsetof(lungstream_client_options, security_dir), 0);
  in->struct_size = static_cast<std::uint32_t>(offsetof(lungstream_client_options, security_dir));
  in->max_vertices = 55;
  lungstream_client_options out{};
  lungstream_client_options_init(&out);
  ASSERT_TRUE(copy_in(in, &out));
  EXPECT_EQ(out.max_vertices, 55u);
  EXPECT_EQ(out.security_dir, nullptr);  // not the bytes past its struct
}

TEST(StructSize, A05CallersOptionsKeepTheReliableFrameDefaults) {
  // Its struct ends at target_delay_ms, before the frame QoS of 0.6.
  std::vector<unsigned char> bytes(sizeof(lungstream_client_options), 0xEE);
  auto* in = reinterpret_cast<lungstream_client_options*>(bytes.data());
  const std::size_t size = offsetof(lungstream_client_options, frame_delivery);
  std::fill(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size), 0);
  in->struct_size = static_cast<std::uint32_t>(size);
  lungstream_client_options out{};
  lungstream_client_options_init(&out);
  ASSERT_TRUE(copy_in(in, &out));
  EXPECT_EQ(out.frame_delivery, static_cast<std::uint32_t>(LUNGSTREAM_FRAME_DELIVERY_RELIABLE));
  EXPECT_EQ(out.frame_history, 0u);  // 0: the default depth
}

TEST(StructSize, AnInputSmallerThanTheFirstVersionIsRefused) {
  lungstream_client_options in{};
  in.struct_size = 8;
  lungstream_client_options out{};
  EXPECT_FALSE(copy_in(&in, &out));
  in.struct_size = 0;  // a caller that never set it
  EXPECT_FALSE(copy_in(&in, &out));
}

TEST(StructSize, ANewerCallersUnknownFieldsMustBeUnset) {
  // A caller whose struct has 16 more bytes than this library knows.
  std::vector<unsigned char> bytes(sizeof(lungstream_client_options) + 16, 0);
  auto* in = reinterpret_cast<lungstream_client_options*>(bytes.data());
  in->struct_size = static_cast<std::uint32_t>(bytes.size());
  in->max_vertices = 77;
  lungstream_client_options out{};
  lungstream_client_options_init(&out);
  ASSERT_TRUE(copy_in(in, &out));  // unknown tail all zero: fine
  EXPECT_EQ(out.max_vertices, 77u);
  bytes.back() = 1;  // a setting this library would silently lose
  EXPECT_FALSE(copy_in(in, &out));
}

TEST(StructSize, AnOutputSmallerThanTheFirstVersionIsRefused) {
  lungstream_stats full{};
  full.struct_size = sizeof full;
  full.frames_verified = 9;
  full.stale_periods = 3;
  // An older caller's struct ends before stale_periods.
  std::vector<unsigned char> bytes(sizeof(lungstream_stats), 0xAB);
  auto* out = reinterpret_cast<lungstream_stats*>(bytes.data());
  out->struct_size = static_cast<std::uint32_t>(offsetof(lungstream_stats, stale_periods));
  // Smaller than the first version (which has stale_periods): refused.
  EXPECT_FALSE(copy_out(full, out));
  out->struct_size = sizeof(lungstream_stats);
  ASSERT_TRUE(copy_out(full, out));
  EXPECT_EQ(out->frames_verified, 9u);
  EXPECT_EQ(out->stale_periods, 3u);
}

TEST(StructSize, ALargerOutputSaysHowMuchWasWrittenAndKeepsItsTail) {
  lungstream_fiducial full{};
  full.struct_size = sizeof full;
  full.position_mm[2] = 5.0;
  std::vector<unsigned char> bytes(sizeof(lungstream_fiducial) + 8, 0xCD);
  auto* out = reinterpret_cast<lungstream_fiducial*>(bytes.data());
  out->struct_size = static_cast<std::uint32_t>(bytes.size());
  ASSERT_TRUE(copy_out(full, out));
  EXPECT_EQ(out->struct_size, sizeof(lungstream_fiducial));  // the newer caller's extra field: not filled
  EXPECT_EQ(out->position_mm[2], 5.0);
  EXPECT_EQ(bytes.back(), 0xCD);  // beyond what this library knows: untouched
}

}  // namespace
}  // namespace lungstream::sdk
