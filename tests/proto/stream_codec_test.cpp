// The codec through the protocol messages: a StreamInfo and a sequence of
// Frames, serialized and parsed as on the wire, reconstructed bit for bit.
#include "lungstream/proto/stream_codec.h"

#include <gtest/gtest.h>

#include <string>

#include "../codec/synthetic.h"

namespace lungstream::proto {
namespace {

using codec::Basis;
using codec::Grid;
namespace test = codec::test;

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

std::vector<std::int32_t> quantized(const Grid& grid, const std::vector<float>& p) {
  std::vector<std::int32_t> q(p.size());
  const Status s = codec::quantize(grid, p, q);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return q;
}

TEST(Streams, ThroughTheProtocolMessages) {
  const test::Surface s = test::sphere(30, 48);
  const Grid grid = *codec::grid_around(s.rest, 0.1);
  const std::span<const float> fields[] = {s.field};
  const Basis basis = *codec::make_basis(grid, s.rest, fields);
  StreamSetup setup;
  setup.stream_id = "patient-7";
  setup.grid = grid;
  setup.vertex_count = s.vertex_count();
  setup.indices = s.indices;
  setup.basis = &basis;
  const Result<v1::StreamInfo> info = describe_stream(setup);
  ASSERT_TRUE(info.ok()) << info.error().message;
  const std::string wire_info = info->SerializeAsString();

  const Result<v1::StreamInfo> parsed = parse_stream_info(bytes_of(wire_info), "patient-7");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  Result<StreamDecoder> decoder = StreamDecoder::create(*parsed);
  ASSERT_TRUE(decoder.ok()) << decoder.error().message;
  EXPECT_EQ(decoder->vertex_count(), s.vertex_count());
  EXPECT_TRUE(test::same_triangles(decoder->indices(), s.indices));
  ASSERT_NE(decoder->basis(), nullptr);
  // A client keeps the indices itself; the frames below decode without them.
  const std::vector<std::uint32_t> taken = decoder->take_indices();
  EXPECT_TRUE(test::same_triangles(taken, s.indices));
  EXPECT_TRUE(decoder->indices().empty());

  StreamEncoder encoder("patient-7", s.vertex_count(), &basis);
  std::vector<std::int32_t> previous, out(s.rest.size()), out_previous;
  for (std::uint64_t seq = 1; seq <= 90; ++seq) {
    const auto q = quantized(grid, test::frame_at(s, static_cast<double>(seq) / 60.0));
    const bool key = seq % 30 == 1;
    Result<v1::Frame> frame =
        key ? encoder.encode(seq, q) : encoder.encode(seq, q, previous, seq - 1);
    ASSERT_TRUE(frame.ok());
    frame->set_server_time_ns(1'700'000'000'000'000'000 +
                              static_cast<std::int64_t>(seq) * 16'666'667);
    const std::string wire = frame->SerializeAsString();
    const Result<v1::Frame> got = parse_frame(bytes_of(wire), "patient-7");
    ASSERT_TRUE(got.ok());
    EXPECT_EQ(got->kind(), key ? v1::FRAME_KIND_KEYFRAME : v1::FRAME_KIND_PREDICTED);
    const auto decoded = decoder->decode(*got, out_previous, out);
    ASSERT_TRUE(decoded.ok()) << decoded.error().message;
    EXPECT_TRUE(decoded->checksum_matches);
    EXPECT_EQ(out, q);
    previous = q;
    out_previous = out;
  }
}

}  // namespace
}  // namespace lungstream::proto
