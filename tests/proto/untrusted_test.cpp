// The protocol messages on untrusted input: every prefix of a StreamInfo and
// a Frame, and hostile messages, through the parsers and the codec glue. Run
// under ASan and UBSan in CI (label "untrusted"), so everything here stays
// small.
#include <gtest/gtest.h>

#include <string>

#include "../codec/synthetic.h"
#include "lungstream/proto/stream_codec.h"

namespace lungstream::proto {
namespace {

namespace test = codec::test;
using Bytes = std::vector<std::uint8_t>;

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// A tiny stream with a basis, and frames whose motion lies outside it, so a
// predicted frame is coded from the previous one.
struct Fixture {
  test::Surface surface = test::sphere(6, 10);
  codec::Grid grid;
  codec::Basis basis;
  std::vector<std::int32_t> q0, qa, qb;  // qb is coded from qa
};

Fixture make_fixture() {
  Fixture f;
  f.grid = *codec::grid_around(f.surface.rest, 0.1);
  const std::span<const float> fields[] = {f.surface.field};
  f.basis = *codec::make_basis(f.grid, f.surface.rest, fields);
  const auto quant = [&](const std::vector<float>& x) {
    std::vector<std::int32_t> q(x.size());
    EXPECT_TRUE(codec::quantize(f.grid, x, q).ok());
    return q;
  };
  f.q0 = quant(test::frame_at(f.surface, 0.5));
  f.qa = quant(test::frame_at(f.surface, 0.5, false, 0.7));
  f.qb = quant(test::frame_at(f.surface, 0.5 + 1.0 / 60, false, 0.7));
  return f;
}

StreamSetup setup_for(const Fixture& f) {
  StreamSetup setup;
  setup.stream_id = "s1";
  setup.grid = f.grid;
  setup.vertex_count = f.surface.vertex_count();
  setup.indices = f.surface.indices;
  setup.basis = &f.basis;
  return setup;
}

Bytes with_u32_at(Bytes b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  return b;
}

TEST(Truncation, EveryPrefixOfStreamInfoAndFrameMessages) {
  const Fixture p = make_fixture();
  const std::string info = describe_stream(setup_for(p))->SerializeAsString();
  for (std::size_t len = 0; len < info.size(); ++len) {
    // A protobuf prefix may be a valid, shorter message; then the stream
    // checks must refuse it (the topology and basis come last but one).
    const auto parsed = parse_stream_info(bytes_of(info.substr(0, len)));
    if (!parsed.ok()) continue;
    EXPECT_FALSE(StreamDecoder::create(*parsed).ok()) << len;
  }
  Result<StreamDecoder> decoder = StreamDecoder::create(*parse_stream_info(bytes_of(info)));
  ASSERT_TRUE(decoder.ok());
  StreamEncoder encoder("s1", p.surface.vertex_count(), &p.basis);
  const std::string frame = encoder.encode(9, p.qb, p.qa, 8)->SerializeAsString();
  std::vector<std::int32_t> out(p.q0.size());
  ASSERT_TRUE(decoder->decode(*parse_frame(bytes_of(frame)), p.qa, out).ok());
  for (std::size_t len = 0; len < frame.size(); ++len) {
    const auto parsed = parse_frame(bytes_of(frame.substr(0, len)));
    if (!parsed.ok()) continue;
    const auto decoded = decoder->decode(*parsed, p.qa, out);
    EXPECT_TRUE(!decoded.ok() || !decoded->checksum_matches) << len;
  }
}

TEST(Hostile, StreamInfo) {
  const Fixture p = make_fixture();
  const v1::StreamInfo good = *describe_stream(setup_for(p));
  ASSERT_TRUE(StreamDecoder::create(good).ok());
  const auto refused = [](const v1::StreamInfo& info) { return !StreamDecoder::create(info).ok(); };
  v1::StreamInfo m = good;
  m.set_protocol_version(kProtocolVersion + 1);
  EXPECT_TRUE(refused(m));
  EXPECT_FALSE(parse_stream_info(bytes_of(m.SerializeAsString())).ok());
  m = good;
  m.set_vertex_count(1u << 30);
  EXPECT_TRUE(refused(m)) << "absurd vertex count";
  m = good;
  m.set_vertex_count(good.vertex_count() + 1);
  EXPECT_TRUE(refused(m)) << "vertex count differs from the topology's";
  m = good;
  m.set_triangle_count(good.triangle_count() - 1);
  EXPECT_TRUE(refused(m));
  m = good;
  m.mutable_codec()->set_id(v1::CODEC_ID_UNSPECIFIED);
  EXPECT_TRUE(refused(m));
  m = good;
  m.mutable_codec()->set_format_version(2);
  EXPECT_TRUE(refused(m));
  m = good;
  m.mutable_grid()->set_step_mm(0.0);
  EXPECT_TRUE(refused(m));
  m = good;
  m.set_units(v1::LENGTH_UNIT_UNSPECIFIED);
  EXPECT_TRUE(refused(m));
  m = good;
  m.mutable_codec()->mutable_basis()->push_back('\0');
  EXPECT_TRUE(refused(m)) << "trailing byte in the basis";
  // A topology whose indices pass the vertex count it declares.
  std::vector<std::uint32_t> big = p.surface.indices;
  big[4] = p.surface.vertex_count() + 5;
  Bytes t(codec::topology_bound(big.size(), p.surface.vertex_count() + 6));
  t.resize(*codec::encode_topology(big, p.surface.vertex_count() + 6, t));
  t = with_u32_at(t, 1, p.surface.vertex_count());
  m = good;
  m.set_topology(t.data(), t.size());
  EXPECT_TRUE(refused(m)) << "index out of range";
}

TEST(Hostile, AStreamInfoBeyondTheDecodersOwnLimitsIsRefused) {
  const Fixture p = make_fixture();
  const v1::StreamInfo good = *describe_stream(setup_for(p));
  codec::DescriptionLimits limits;
  limits.max_vertices = good.vertex_count();
  limits.max_triangles = good.triangle_count();
  ASSERT_TRUE(StreamDecoder::create(good, limits).ok());
  limits.max_triangles = good.triangle_count() - 1;
  const Result<StreamDecoder> fewer_triangles = StreamDecoder::create(good, limits);
  ASSERT_FALSE(fewer_triangles.ok());
  EXPECT_NE(fewer_triangles.error().message.find("triangles"), std::string::npos);
  limits.max_triangles = good.triangle_count();
  limits.max_vertices = good.vertex_count() - 1;
  EXPECT_FALSE(StreamDecoder::create(good, limits).ok());
}

TEST(Hostile, FrameMessages) {
  const Fixture p = make_fixture();
  Result<StreamDecoder> decoder = StreamDecoder::create(*describe_stream(setup_for(p)));
  ASSERT_TRUE(decoder.ok());
  StreamEncoder encoder("s1", p.surface.vertex_count(), &p.basis);
  const v1::Frame key = *encoder.encode(5, p.qa);
  const v1::Frame predicted = *encoder.encode(6, p.qb, p.qa, 5);
  ASSERT_EQ(codec::read_frame_info(bytes_of(predicted.payload()))->prediction,
            codec::Prediction::previous);
  std::vector<std::int32_t> out(p.q0.size());
  ASSERT_TRUE(decoder->decode(key, {}, out)->checksum_matches);
  ASSERT_TRUE(decoder->decode(predicted, p.qa, out)->checksum_matches);

  v1::Frame f = key;
  f.set_stream_id("s2");
  EXPECT_FALSE(decoder->decode(f, {}, out).ok()) << "wrong stream id";
  EXPECT_FALSE(parse_frame(bytes_of(f.SerializeAsString()), "s1").ok());
  f = key;
  f.set_protocol_version(0);
  EXPECT_FALSE(decoder->decode(f, {}, out).ok());
  EXPECT_FALSE(parse_frame(bytes_of(f.SerializeAsString())).ok()) << "wrong version";
  f = predicted;
  f.set_kind(v1::FRAME_KIND_KEYFRAME);
  EXPECT_FALSE(decoder->decode(f, p.qa, out).ok()) << "a keyframe that needs a reference";
  f = predicted;
  f.set_predicted_from(6);
  EXPECT_FALSE(decoder->decode(f, p.qa, out).ok()) << "predicted from itself";
  f = key;
  f.set_predicted_from(3);
  EXPECT_FALSE(decoder->decode(f, {}, out).ok()) << "a reference it does not use";
  f = key;
  f.set_kind(static_cast<v1::FrameKind>(9));
  EXPECT_FALSE(decoder->decode(f, {}, out).ok()) << "unknown kind";
  f = key;
  f.set_checksum(key.checksum() ^ 1);
  const auto mismatch = decoder->decode(f, {}, out);
  ASSERT_TRUE(mismatch.ok());
  EXPECT_FALSE(mismatch->checksum_matches);
  // Reordered: a predicted frame decoded against the wrong reference decodes
  // but fails its checksum.
  const auto reordered = decoder->decode(predicted, p.qb, out);
  ASSERT_TRUE(reordered.ok());
  EXPECT_FALSE(reordered->checksum_matches);
}

TEST(Hostile, ControlAndStatusMessages) {
  v1::Control c;
  c.set_stream_id("s1");
  c.set_protocol_version(kProtocolVersion);
  c.set_client_id("headset-3");
  c.mutable_keyframe_request()->set_reason(v1::KeyframeRequest::REASON_CHECKSUM_MISMATCH);
  ASSERT_TRUE(parse_control(bytes_of(c.SerializeAsString()), "s1").ok());
  EXPECT_FALSE(parse_control(bytes_of(c.SerializeAsString()), "s2").ok());
  c.set_protocol_version(3);
  EXPECT_FALSE(parse_control(bytes_of(c.SerializeAsString())).ok());
  v1::ClientStatus s;
  s.set_stream_id("s1");
  s.set_protocol_version(kProtocolVersion);
  s.set_frames_verified(10);
  ASSERT_TRUE(parse_client_status(bytes_of(s.SerializeAsString())).ok());
  const Bytes garbage = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_FALSE(parse_client_status(garbage).ok());
  EXPECT_FALSE(parse_control(garbage).ok());
  EXPECT_FALSE(parse_frame(garbage).ok());
  EXPECT_FALSE(parse_stream_info(garbage).ok());
}

}  // namespace
}  // namespace lungstream::proto
