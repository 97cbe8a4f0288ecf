// Round trips of the frame codec: quantization bounds, checksum, topology,
// basis, and long breathing sequences reconstructed bit for bit.
#include "lungstream/codec/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "synthetic.h"

namespace lungstream::codec {
namespace {

std::vector<std::int32_t> quantized(const Grid& grid, const std::vector<float>& p) {
  std::vector<std::int32_t> q(p.size());
  const Status s = quantize(grid, p, q);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return q;
}

TEST(Grid, QuantizationErrorIsAtMostHalfAStep) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-300.0f, 300.0f);
  for (double step : {0.1, 0.05, 0.37, 1.0}) {
    std::vector<float> p(3000);
    for (float& v : p) v = coord(rng);
    const Result<Grid> grid = grid_around(p, step);
    ASSERT_TRUE(grid.ok());
    const auto q = quantized(*grid, p);
    double worst = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double back = grid->origin_mm[i % 3] + q[i] * grid->step_mm;
      worst = std::max(worst, std::abs(back - static_cast<double>(p[i])));
    }
    EXPECT_LE(worst, step / 2 * (1 + 1e-12)) << "step " << step;
    EXPECT_GT(worst, step / 4) << "the error should use most of its bound on random input";
  }
}

// The definition quantize must equal, value for value, on every path.
std::int32_t quantize_by_definition(const Grid& grid, float p, std::size_t axis) {
  return static_cast<std::int32_t>(
      std::round((static_cast<double>(p) - grid.origin_mm[axis]) / grid.step_mm));
}

TEST(Grid, QuantizeEqualsTheDefinitionIncludingTiesAndNearTies) {
  std::mt19937 rng(11);
  for (double step : {0.1, 0.25, 0.5, 0.037, 1.0}) {
    Grid grid;
    grid.step_mm = step;
    grid.origin_mm = {1.5, -20.25, 300.0};
    std::vector<float> p(3 * 40000);
    std::uniform_real_distribution<float> coord(-400.0f, 400.0f);
    std::uniform_int_distribution<int> kind(0, 3), k(-4000, 4000);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double o = grid.origin_mm[i % 3];
      switch (kind(rng)) {
        case 0: p[i] = coord(rng); break;                                    // anywhere
        case 1: p[i] = static_cast<float>(o + (k(rng) + 0.5) * step); break;  // a (near) tie
        case 2: p[i] = std::nextafter(static_cast<float>(o + (k(rng) + 0.5) * step), 0.0f); break;
        default: p[i] = static_cast<float>(o + k(rng) * step); break;        // on the grid
      }
    }
    const auto q = quantized(grid, p);
    for (std::size_t i = 0; i < p.size(); ++i)
      ASSERT_EQ(q[i], quantize_by_definition(grid, p[i], i % 3))
          << "value " << i << " = " << p[i] << ", step " << step;
  }
}

TEST(Grid, BadValuesDeepInALargeBufferAreFound) {
  Grid grid;
  for (float bad : {NAN, INFINITY, 1e30f}) {
    std::vector<float> p(3 * 10000, 1.0f);
    p[3 * 7777 + 1] = bad;
    std::vector<std::int32_t> q(p.size());
    const Status s = quantize(grid, p, q);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("coordinate 23332"), std::string::npos) << s.error().message;
  }
}

TEST(Grid, RefusesBadInput) {
  Grid grid;
  std::vector<std::int32_t> q(3);
  EXPECT_FALSE(quantize(grid, std::vector<float>{1, 2, NAN}, q).ok());
  EXPECT_FALSE(quantize(grid, std::vector<float>{1, 2, 1e30f}, q).ok());
  EXPECT_FALSE(quantize(grid, std::vector<float>{1, 2}, q).ok());
  grid.step_mm = 0.0;
  EXPECT_FALSE(quantize(grid, std::vector<float>{1, 2, 3}, q).ok());
  grid.step_mm = 0.1;
  grid.origin_mm[1] = INFINITY;
  EXPECT_FALSE(validate(grid).ok());
}

TEST(Checksum, IsXxh64) {
  // Published XXH64 values (seed 0).
  const auto h = [](std::string_view s) {
    return xxh64({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
  };
  EXPECT_EQ(h(""), 0xEF46DB3751D8E999ull);
  EXPECT_EQ(h("a"), 0xD24EC4F1A98C6E5Bull);
  EXPECT_EQ(h("abc"), 0x44BC2CF5AD770999ull);
  EXPECT_EQ(h("Nobody inspects the spammish repetition"), 0xFBCEA83C8A378BF1ull);
  const std::vector<std::int32_t> q{1, -2, 3};
  EXPECT_EQ(checksum(q), xxh64({reinterpret_cast<const std::uint8_t*>(q.data()), 12}));
  std::vector<std::int32_t> other = q;
  other[2] = 4;
  EXPECT_NE(checksum(q), checksum(other));
}

TEST(Topology, RoundTrip) {
  const test::Surface s = test::sphere(40, 64);
  std::vector<std::uint8_t> coded(topology_bound(s.indices.size(), s.vertex_count()));
  const Result<std::size_t> n = encode_topology(s.indices, s.vertex_count(), coded);
  ASSERT_TRUE(n.ok());
  coded.resize(*n);
  EXPECT_LT(*n, s.indices.size() * 4 / 3) << "the index codec should beat raw uint32 by far";
  const Result<TopologyInfo> info = read_topology_info(coded);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->vertex_count, s.vertex_count());
  EXPECT_EQ(info->triangle_count, s.indices.size() / 3);
  std::vector<std::uint32_t> back(s.indices.size());
  ASSERT_TRUE(decode_topology(coded, back).ok());
  EXPECT_TRUE(test::same_triangles(back, s.indices));
}

TEST(Topology, RefusesInvalidTriangleLists) {
  std::vector<std::uint8_t> out(1024);
  EXPECT_FALSE(encode_topology(std::vector<std::uint32_t>{0, 1}, 3, out).ok());
  EXPECT_FALSE(encode_topology(std::vector<std::uint32_t>{0, 1, 3}, 3, out).ok());
  EXPECT_FALSE(encode_topology(std::vector<std::uint32_t>{0, 1, 2}, 0, out).ok());
}

TEST(Basis, RoundTripAndPrediction) {
  const test::Surface s = test::sphere(30, 48);
  const Grid grid = *grid_around(s.rest, 0.1);
  const std::span<const float> fields[] = {s.field, s.field2};
  const Result<Basis> basis = make_basis(grid, s.rest, fields);
  ASSERT_TRUE(basis.ok()) << basis.error().message;
  EXPECT_EQ(basis->field_count(), 2u);
  std::vector<std::uint8_t> coded(basis_bound(basis->vertex_count(), basis->field_count()));
  const Result<std::size_t> n = encode_basis(*basis, coded);
  ASSERT_TRUE(n.ok());
  coded.resize(*n);
  const Result<Basis> back = decode_basis(coded, s.vertex_count());
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->fraction_bits(), basis->fraction_bits());
  EXPECT_TRUE(std::ranges::equal(back->anchor(), basis->anchor()));
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_TRUE(std::ranges::equal(back->field(k), basis->field(k)));
  EXPECT_FALSE(decode_basis(coded, s.vertex_count() + 1).ok());
}

TEST(Basis, RefusesBadInput) {
  const test::Surface s = test::sphere(4, 8);
  const Grid grid;
  const std::vector<float> short_field(s.rest.size() - 3);
  const std::span<const float> mismatched[] = {short_field};
  EXPECT_FALSE(make_basis(grid, s.rest, mismatched).ok());
  EXPECT_FALSE(make_basis(grid, s.rest, {}).ok());
  std::vector<float> bad = s.field;
  bad[5] = NAN;
  const std::span<const float> nan_field[] = {bad};
  EXPECT_FALSE(make_basis(grid, s.rest, nan_field).ok());
}

struct SequenceResult {
  std::size_t keyframe_bytes = 0, predicted_bytes = 0, frames = 0;
  std::size_t basis_frames = 0, previous_frames = 0, intra_frames = 0;
};

// Encodes `seconds` of breathing at 60 Hz with a keyframe every second and
// checks that every frame decodes to exactly the encoder's integers.
SequenceResult run_sequence(const test::Surface& s, const Basis* basis, const Grid& grid,
                            double seconds, bool second_field, double off_basis_mm) {
  FrameEncoder encoder(s.vertex_count(), basis);
  FrameDecoder decoder(s.vertex_count(), basis);
  std::vector<std::uint8_t> payload(
      frame_bound(s.vertex_count(), basis ? basis->field_count() : 0));
  std::vector<std::int32_t> previous, decoded(s.rest.size()), decoded_previous;
  SequenceResult result;
  const int frames = static_cast<int>(seconds * 60);
  for (int f = 0; f < frames; ++f) {
    const auto q = quantized(grid, test::frame_at(s, f / 60.0, second_field, off_basis_mm));
    const bool keyframe = f % 60 == 0;
    const Result<std::size_t> n = keyframe ? encoder.encode_keyframe(q, payload)
                                           : encoder.encode_predicted(q, previous, payload);
    EXPECT_TRUE(n.ok());
    if (!n.ok()) break;
    const std::span<const std::uint8_t> bytes(payload.data(), *n);
    const Result<FrameInfo> info = read_frame_info(bytes);
    EXPECT_TRUE(info.ok());
    if (!info.ok()) break;
    if (keyframe) {
      EXPECT_FALSE(info->needs_reference());
    }
    result.intra_frames += info->prediction == Prediction::none;
    result.basis_frames += info->prediction == Prediction::basis;
    result.previous_frames += info->prediction == Prediction::previous;
    // The decoder only ever sees its own earlier output as the reference.
    const Status st = decoder.decode(bytes, decoded_previous, decoded);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().message);
    EXPECT_EQ(decoded, q) << "frame " << f << " is not bit-exact";
    if (decoded != q) break;
    (keyframe ? result.keyframe_bytes : result.predicted_bytes) += *n;
    ++result.frames;
    previous = q;
    decoded_previous = decoded;
  }
  return result;
}

TEST(Frames, BitExactOverManyFramesWithTheBasis) {
  const test::Surface s = test::sphere(60, 96);
  const Grid grid = *grid_around(s.rest, 0.1);
  const std::span<const float> fields[] = {s.field, s.field2};
  const Basis basis = *make_basis(grid, s.rest, fields);
  const SequenceResult r = run_sequence(s, &basis, grid, 20.0, true, 0.0);
  EXPECT_EQ(r.frames, 1200u);
  // The motion lies in the basis: frames are coded from it, and small.
  EXPECT_GT(r.basis_frames, 1100u);
  const double bits_per_vertex = 8.0 * static_cast<double>(r.keyframe_bytes + r.predicted_bytes) /
                                 static_cast<double>(r.frames) / s.vertex_count();
  EXPECT_LT(bits_per_vertex, 1.0);
}

TEST(Frames, BitExactWithMotionOutsideTheBasis) {
  const test::Surface s = test::sphere(40, 64);
  const Grid grid = *grid_around(s.rest, 0.1);
  const std::span<const float> fields[] = {s.field};
  const Basis basis = *make_basis(grid, s.rest, fields);
  // Second field and a wobble that the one-field basis cannot explain.
  const SequenceResult r = run_sequence(s, &basis, grid, 6.0, true, 0.8);
  EXPECT_EQ(r.frames, 360u);
}

TEST(Frames, BitExactWithoutBasis) {
  const test::Surface s = test::sphere(40, 64);
  const Grid grid = *grid_around(s.rest, 0.05);
  const SequenceResult r = run_sequence(s, nullptr, grid, 6.0, false, 0.0);
  EXPECT_EQ(r.frames, 360u);
  EXPECT_EQ(r.intra_frames, 6u);
  EXPECT_EQ(r.previous_frames, 354u);
  EXPECT_LT(r.predicted_bytes / 354, r.keyframe_bytes / 6) << "temporal prediction should pay";
}

TEST(Frames, EncoderRefusesWrongSizes) {
  FrameEncoder encoder(10, nullptr);
  std::vector<std::uint8_t> out(frame_bound(10, 0));
  std::vector<std::int32_t> q(30), wrong(27);
  EXPECT_TRUE(encoder.encode_keyframe(q, out).ok());
  EXPECT_FALSE(encoder.encode_keyframe(wrong, out).ok());
  EXPECT_FALSE(encoder.encode_predicted(q, wrong, out).ok());
  std::vector<std::uint8_t> small(8);
  EXPECT_FALSE(encoder.encode_keyframe(q, small).ok());
  EXPECT_THROW(FrameEncoder(0, nullptr), std::invalid_argument);
}

TEST(Streams, DecoderFollowsTheEncoder) {
  const test::Surface s = test::sphere(30, 48);
  const Grid grid = *grid_around(s.rest, 0.1);
  const std::span<const float> fields[] = {s.field};
  const Basis basis = *make_basis(grid, s.rest, fields);
  std::vector<std::uint8_t> topology(topology_bound(s.indices.size(), s.vertex_count()));
  topology.resize(*encode_topology(s.indices, s.vertex_count(), topology));
  std::vector<std::uint8_t> coded_basis(basis_bound(s.vertex_count(), 1));
  coded_basis.resize(*encode_basis(basis, coded_basis));
  StreamParams params;
  params.vertex_count = s.vertex_count();
  params.triangle_count = static_cast<std::uint32_t>(s.indices.size() / 3);
  params.grid = grid;
  params.topology = topology;
  params.basis = coded_basis;

  Result<StreamDecoder> decoder = StreamDecoder::create(params);
  ASSERT_TRUE(decoder.ok()) << decoder.error().message;
  EXPECT_EQ(decoder->vertex_count(), s.vertex_count());
  EXPECT_TRUE(test::same_triangles(decoder->indices(), s.indices));
  ASSERT_NE(decoder->basis(), nullptr);
  // A client keeps the indices itself; the frames below decode without them.
  const std::vector<std::uint32_t> taken = decoder->take_indices();
  EXPECT_TRUE(test::same_triangles(taken, s.indices));
  EXPECT_TRUE(decoder->indices().empty());

  StreamEncoder encoder(s.vertex_count(), &basis);
  std::vector<std::uint8_t> payload(frame_bound(s.vertex_count(), 1));
  std::vector<std::int32_t> previous, out(s.rest.size()), out_previous;
  for (std::uint64_t seq = 1; seq <= 90; ++seq) {
    const auto q = quantized(grid, test::frame_at(s, static_cast<double>(seq) / 60.0));
    const bool key = seq % 30 == 1;
    const Result<StreamEncoder::Encoded> frame =
        key ? encoder.encode(seq, q, {}, 0, payload)
            : encoder.encode(seq, q, previous, seq - 1, payload);
    ASSERT_TRUE(frame.ok());
    EXPECT_EQ(frame->header.seq, seq);
    EXPECT_EQ(frame->header.kind, key ? FrameKind::keyframe : FrameKind::predicted);
    EXPECT_EQ(frame->header.checksum, checksum(q));
    const auto decoded = decoder->decode(
        frame->header, std::span(payload.data(), frame->payload_size), out_previous, out);
    ASSERT_TRUE(decoded.ok()) << decoded.error().message;
    EXPECT_TRUE(decoded->checksum_matches);
    EXPECT_EQ(out, q);
    previous = q;
    out_previous = out;
  }
}

}  // namespace
}  // namespace lungstream::codec
