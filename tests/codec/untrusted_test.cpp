// The decoders on untrusted input: golden bytes of the current version,
// every prefix of valid payloads, and hostile payloads and frame headers.
// Run under ASan and UBSan in CI (label "untrusted"), so everything here
// stays small.
#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <random>

#include "lungstream/codec/codec.h"
#include "synthetic.h"

namespace lungstream::codec {
namespace {

using Bytes = std::vector<std::uint8_t>;

// A tiny stream whose payloads are short enough to spell out.
constexpr std::uint32_t kGoldenVertices = 4;
const std::vector<std::int32_t> kGoldenQ = {10, -20, 30, 11, -19, 29, 9, -21, 31, 1000, 0, -1000};

Basis golden_basis() {
  // Anchor on the grid points above, one field moving x by 1 mm per unit.
  Grid grid;  // origin 0, step 0.1
  std::vector<float> anchor;
  for (std::int32_t v : kGoldenQ) anchor.push_back(static_cast<float>(v) * 0.1f);
  const std::vector<float> field = {1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0};
  const std::span<const float> fields[] = {field};
  return *make_basis(grid, anchor, fields);
}

// Golden payloads of format version 1. A change here is a wire change: bump
// kFormatVersion and keep decoding the old one, or agree the break.
const Bytes kGoldenBasisFrame = {
    0x01, 0x01, 0x04, 0x00, 0x00, 0x00,  // version 1, prediction basis, 4 vertices
    0x01,                                // 1 coefficient
    0x00, 0x28, 0x00, 0x00,              // c = 10240: x moves 10 grid steps
    0x02, 0x00, 0x00, 0x00,              // 2 nonzero residuals
    0x00, 0x04, 0x00, 0x00, 0x00,        // raw section of 4 bytes
    0x01, 0x01,                          // run 1 (skip x0), value -1 at y0
    0x09, 0x04,                          // run 9, value +2 at z3
};
const Bytes kGoldenPreviousFrame = {
    0x01, 0x02, 0x04, 0x00, 0x00, 0x00,  // version 1, prediction previous, 4 vertices
    0x01, 0x00, 0x00, 0x00,              // 1 nonzero residual
    0x00, 0x02, 0x00, 0x00, 0x00,        // raw section of 2 bytes
    0x0B, 0x03,                          // run 11, value -2 at z3
};

TEST(Golden, BasisFrameDecodes) {
  const Basis basis = golden_basis();
  ASSERT_EQ(basis.fraction_bits(), 12u);
  FrameDecoder decoder(kGoldenVertices, &basis);
  std::vector<std::int32_t> out(12);
  const Status s = decoder.decode(kGoldenBasisFrame, {}, out);
  ASSERT_TRUE(s.ok()) << s.error().message;
  // The field is scaled to 2^18 in units of step/2^12; c = 10240 moves x by
  // 10240 * 2^18 / 2^28 = 10 grid steps; then the residuals.
  const std::vector<std::int32_t> expected = {20, -21, 30, 21, -19, 29, 19, -21, 31, 1010, 0, -998};
  EXPECT_EQ(out, expected);
}

TEST(Golden, PreviousFrameDecodes) {
  FrameDecoder decoder(kGoldenVertices, nullptr);
  std::vector<std::int32_t> out(12);
  ASSERT_TRUE(decoder.decode(kGoldenPreviousFrame, kGoldenQ, out).ok());
  std::vector<std::int32_t> expected = kGoldenQ;
  expected[11] -= 2;
  EXPECT_EQ(out, expected);
}

TEST(Golden, EncoderWritesTheGoldenBytes) {
  Bytes out(frame_bound(kGoldenVertices, 0));
  std::vector<std::int32_t> reference = kGoldenQ;
  std::vector<std::int32_t> q = kGoldenQ;
  q[11] -= 2;
  FrameEncoder plain(kGoldenVertices, nullptr);
  const Result<std::size_t> n = plain.encode_predicted(q, reference, out);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(*n)),
            kGoldenPreviousFrame);
}

// An intra keyframe of kGoldenQ: a zstd section holding the meshoptimizer
// vertex stream. Only decoding is pinned here: zstd's encoder output may
// change between library versions, its format may not.
const Bytes kGoldenIntraFrame = {
    0x01, 0x00, 0x04, 0x00, 0x00, 0x00,  // version 1, prediction none, 4 vertices
    0x01, 0x5D, 0x00, 0x00, 0x00,        // zstd section of 93 bytes
    0x46, 0x00, 0x00, 0x00,              // stored in 70
    0x28, 0xB5, 0x2F, 0xFD, 0x20, 0x5D, 0xED, 0x01, 0x00, 0xB4, 0x02, 0xA0, 0x01, 0x2F,
    0x00, 0x00, 0x00, 0x03, 0x41, 0x01, 0x03, 0x00, 0x00, 0x00, 0x06, 0x00, 0x00, 0x2A,
    0x01, 0x02, 0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00, 0x04, 0x0D, 0x07, 0x01, 0x01,
    0x0A, 0x00, 0x00, 0x00, 0xEC, 0xFF, 0xFF, 0xFF, 0x1E, 0x00, 0x00, 0x00, 0x06, 0x00,
    0x39, 0x02, 0x14, 0x06, 0x3A, 0xD7, 0x40, 0x4A, 0x14, 0x14, 0x53, 0xC8, 0x30, 0x97,
};

TEST(Golden, IntraKeyframeDecodes) {
  FrameDecoder decoder(kGoldenVertices, nullptr);
  std::vector<std::int32_t> out(12);
  const Status s = decoder.decode(kGoldenIntraFrame, {}, out);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(out, kGoldenQ);
  FrameEncoder encoder(kGoldenVertices, nullptr);
  Bytes fresh(frame_bound(kGoldenVertices, 0));
  fresh.resize(*encoder.encode_keyframe(kGoldenQ, fresh));
  EXPECT_EQ(Bytes(fresh.begin(), fresh.begin() + 6),
            Bytes(kGoldenIntraFrame.begin(), kGoldenIntraFrame.begin() + 6));
  std::vector<std::int32_t> back(12);
  ASSERT_TRUE(decoder.decode(fresh, {}, back).ok());
  EXPECT_EQ(back, kGoldenQ);
}

// The decoder's basis prediction (vectorized where the CPU allows) against
// the formula of codec.h, evaluated here in plain int64, on random data with
// negative values and coefficients large enough to clamp.
TEST(Golden, BasisPredictionFollowsTheFormula) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coord(-400.0f, 400.0f), disp(-30.0f, 30.0f);
  const std::uint32_t n = 257;  // not a multiple of the vector width
  std::vector<float> anchor(3 * n), field(3 * n);
  for (float& v : anchor) v = coord(rng);
  for (float& v : field) v = disp(rng);
  const std::span<const float> fields[] = {field};
  // A very fine grid leaves few fraction bits, so large coefficients clamp.
  Grid fine;
  fine.step_mm = 1e-6;
  for (const Grid& grid : {Grid{}, fine}) {
    const Basis basis = *make_basis(grid, anchor, fields);
    FrameDecoder decoder(n, &basis);
    std::vector<std::int32_t> out(3 * n);
    std::size_t clamped = 0;
    for (std::int32_t c : {0, 1, -1, 12345, -98765, 1 << 22, -(1 << 26), 2147483647, -2147483647}) {
      Bytes payload = {0x01, 0x01};
      for (int i = 0; i < 4; ++i) payload.push_back(static_cast<std::uint8_t>(n >> (8 * i)));
      payload.push_back(1);
      for (int i = 0; i < 4; ++i)
        payload.push_back(static_cast<std::uint8_t>(static_cast<std::uint32_t>(c) >> (8 * i)));
      payload.insert(payload.end(), {0, 0, 0, 0, 0, 0, 0, 0, 0});  // no residual
      ASSERT_TRUE(decoder.decode(payload, {}, out).ok());
      const unsigned shift = basis.fraction_bits() + 16;
      for (std::size_t i = 0; i < out.size(); ++i) {
        const std::int64_t acc = std::int64_t{basis.anchor()[i]} * 65536 +
                                 std::int64_t{c} * basis.field(0)[i] +
                                 (std::int64_t{1} << (shift - 1));
        const std::int64_t p = std::clamp<std::int64_t>(acc >> shift, INT32_MIN, INT32_MAX);
        ASSERT_EQ(out[i], p) << "value " << i << ", coefficient " << c;
        clamped += p == INT32_MIN || p == INT32_MAX;
      }
    }
    if (grid.step_mm < 1e-3) {
      EXPECT_GT(clamped, 0u) << "the fine grid should reach the clamp";
    }
  }
}

// --- every prefix -----------------------------------------------------------

struct Payloads {
  test::Surface surface = test::sphere(6, 10);
  Grid grid;
  Basis basis;
  std::vector<std::int32_t> q0, qa, qb;  // qb is coded from qa
  Bytes intra, from_basis, from_previous, topology, basis_bytes;
};

Payloads make_payloads() {
  Payloads p;
  p.grid = *grid_around(p.surface.rest, 0.1);
  const std::span<const float> fields[] = {p.surface.field};
  p.basis = *make_basis(p.grid, p.surface.rest, fields);
  const auto quant = [&](const std::vector<float>& x) {
    std::vector<std::int32_t> q(x.size());
    EXPECT_TRUE(quantize(p.grid, x, q).ok());
    return q;
  };
  p.q0 = quant(test::frame_at(p.surface, 0.5));
  // Motion outside the basis makes the previous frame the better prediction.
  p.qa = quant(test::frame_at(p.surface, 0.5, false, 0.7));
  p.qb = quant(test::frame_at(p.surface, 0.5 + 1.0 / 60, false, 0.7));
  const std::uint32_t n = p.surface.vertex_count();
  FrameEncoder plain(n, nullptr), with_basis(n, &p.basis);
  Bytes buf(frame_bound(n, 1));
  p.intra.assign(buf.begin(),
                 buf.begin() + static_cast<std::ptrdiff_t>(*plain.encode_keyframe(p.q0, buf)));
  p.from_basis.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(
                                                     *with_basis.encode_keyframe(p.q0, buf)));
  p.from_previous.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(
                                                        *plain.encode_predicted(p.qb, p.qa, buf)));
  p.topology.resize(topology_bound(p.surface.indices.size(), n));
  p.topology.resize(*encode_topology(p.surface.indices, n, p.topology));
  p.basis_bytes.resize(basis_bound(n, 1));
  p.basis_bytes.resize(*encode_basis(p.basis, p.basis_bytes));
  return p;
}

TEST(Truncation, EveryPrefixOfEveryFramePayloadIsRefused) {
  const Payloads p = make_payloads();
  const std::uint32_t n = p.surface.vertex_count();
  ASSERT_EQ(read_frame_info(p.from_basis)->prediction, Prediction::basis);
  ASSERT_EQ(read_frame_info(p.from_previous)->prediction, Prediction::previous);
  FrameDecoder decoder(n, &p.basis);
  std::vector<std::int32_t> out(p.q0.size());
  for (const Bytes* payload : {&p.intra, &p.from_basis, &p.from_previous}) {
    ASSERT_TRUE(decoder.decode(*payload, p.qa, out).ok());
    for (std::size_t len = 0; len < payload->size(); ++len)
      EXPECT_FALSE(decoder.decode(std::span(payload->data(), len), p.qa, out).ok())
          << "prefix of " << len << " of " << payload->size() << " bytes";
  }
}

TEST(Truncation, EveryPrefixOfTopologyAndBasisIsRefused) {
  const Payloads p = make_payloads();
  const std::uint32_t n = p.surface.vertex_count();
  std::vector<std::uint32_t> indices(p.surface.indices.size());
  ASSERT_TRUE(decode_topology(p.topology, indices).ok());
  for (std::size_t len = 0; len < p.topology.size(); ++len)
    EXPECT_FALSE(decode_topology(std::span(p.topology.data(), len), indices).ok()) << len;
  ASSERT_TRUE(decode_basis(p.basis_bytes, n).ok());
  for (std::size_t len = 0; len < p.basis_bytes.size(); ++len)
    EXPECT_FALSE(decode_basis(std::span(p.basis_bytes.data(), len), n).ok()) << len;
}

// --- hostile input ------------------------------------------------------------

Bytes with_u32_at(Bytes b, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  return b;
}

TEST(Hostile, FramePayloads) {
  const Basis basis = golden_basis();
  FrameDecoder decoder(kGoldenVertices, &basis);
  FrameDecoder no_basis(kGoldenVertices, nullptr);
  std::vector<std::int32_t> out(12);
  const auto refused = [&](const Bytes& b, std::span<const std::int32_t> ref = kGoldenQ) {
    return !decoder.decode(b, ref, out).ok();
  };
  Bytes b = kGoldenBasisFrame;
  b[0] = 2;
  EXPECT_TRUE(refused(b)) << "unknown version";
  b = kGoldenBasisFrame;
  b[1] = 7;
  EXPECT_TRUE(refused(b)) << "unknown prediction";
  EXPECT_TRUE(refused(with_u32_at(kGoldenBasisFrame, 2, 0xFFFFFFFFu))) << "absurd vertex count";
  EXPECT_TRUE(refused(with_u32_at(kGoldenBasisFrame, 2, 5))) << "another vertex count";
  b = kGoldenBasisFrame;
  b.push_back(0);
  EXPECT_TRUE(refused(b)) << "trailing byte";
  b = kGoldenBasisFrame;
  b[6] = 2;
  EXPECT_TRUE(refused(b)) << "coefficient count differs from the basis";
  EXPECT_TRUE(refused(with_u32_at(kGoldenBasisFrame, 11, 13))) << "more nonzeros than values";
  EXPECT_TRUE(refused(with_u32_at(kGoldenBasisFrame, 16, 0xFFFFFFF0u))) << "absurd section size";
  b = kGoldenBasisFrame;
  b[15] = 9;
  EXPECT_TRUE(refused(b)) << "unknown section method";
  b = kGoldenBasisFrame;
  b[22] = 0x7F;
  EXPECT_TRUE(refused(b)) << "a run past the end";
  EXPECT_FALSE(no_basis.decode(kGoldenBasisFrame, {}, out).ok()) << "basis frame, no basis";
  EXPECT_TRUE(refused(kGoldenPreviousFrame, {})) << "no reference";
  // A residual that pushes a coordinate beyond int32.
  const Bytes overflow = {0x01, 0x02, 0x04, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00,
                          0x06, 0x00, 0x00, 0x00, 0x00, 0xFE, 0xFF, 0xFF, 0xFF, 0x1F};
  EXPECT_TRUE(refused(overflow));
  // An over-long varint.
  const Bytes overlong = {0x01, 0x02, 0x04, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00,
                          0x00, 0x00, 0x0C, 0x00, 0x00, 0x00, 0x00, 0xFF, 0xFF,
                          0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F};
  EXPECT_TRUE(refused(overlong));
  // A zstd section that claims more than it holds.
  const Bytes bad_zstd = {0x01, 0x02, 0x04, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x02,
                          0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x28, 0xB5, 0x2F, 0xFD};
  EXPECT_TRUE(refused(bad_zstd));
}

TEST(Hostile, RandomBytesNeverCrashTheDecoders) {
  const Payloads p = make_payloads();
  const std::uint32_t n = p.surface.vertex_count();
  FrameDecoder decoder(n, &p.basis);
  std::vector<std::int32_t> out(p.q0.size());
  std::vector<std::uint32_t> indices(p.surface.indices.size());
  std::mt19937 rng(11);
  // Mutations of valid payloads reach deeper than pure noise.
  for (int round = 0; round < 3000; ++round) {
    const Bytes* base[] = {&p.intra, &p.from_basis, &p.from_previous, &p.topology, &p.basis_bytes};
    Bytes b = *base[round % 5];
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    (void)decoder.decode(b, p.qa, out);
    (void)decode_topology(b, indices);
    (void)decode_basis(b, n);
  }
  SUCCEED();
}

// --- streams on plain structs ------------------------------------------------

StreamParams params_of(const Payloads& p) {
  StreamParams params;
  params.vertex_count = p.surface.vertex_count();
  params.triangle_count = static_cast<std::uint32_t>(p.surface.indices.size() / 3);
  params.grid = p.grid;
  params.topology = p.topology;
  params.basis = p.basis_bytes;
  return params;
}

TEST(Hostile, StreamParams) {
  const Payloads p = make_payloads();
  const StreamParams good = params_of(p);
  ASSERT_TRUE(StreamDecoder::create(good).ok());
  const auto refused = [](const StreamParams& s) { return !StreamDecoder::create(s).ok(); };
  StreamParams s = good;
  s.format_version = 2;
  EXPECT_TRUE(refused(s)) << "unknown format version";
  s = good;
  s.vertex_count = 1u << 30;
  EXPECT_TRUE(refused(s)) << "absurd vertex count";
  s = good;
  s.vertex_count = good.vertex_count + 1;
  EXPECT_TRUE(refused(s)) << "vertex count differs from the topology's";
  s = good;
  s.triangle_count = good.triangle_count - 1;
  EXPECT_TRUE(refused(s)) << "triangle count differs from the topology's";
  s = good;
  s.grid.step_mm = 0.0;
  EXPECT_TRUE(refused(s)) << "invalid grid";
  s = good;
  s.topology = {};
  EXPECT_TRUE(refused(s)) << "no topology";
  Bytes basis = p.basis_bytes;
  basis.push_back(0);
  s = good;
  s.basis = basis;
  EXPECT_TRUE(refused(s)) << "trailing byte in the basis";
}

TEST(Hostile, FrameHeaders) {
  const Payloads p = make_payloads();
  const std::uint32_t n = p.surface.vertex_count();
  Result<StreamDecoder> decoder = StreamDecoder::create(params_of(p));
  ASSERT_TRUE(decoder.ok());
  StreamEncoder encoder(n, &p.basis);
  Bytes key_payload(frame_bound(n, 1)), predicted_payload(frame_bound(n, 1));
  const StreamEncoder::Encoded key = *encoder.encode(5, p.qa, {}, 0, key_payload);
  key_payload.resize(key.payload_size);
  const StreamEncoder::Encoded predicted = *encoder.encode(6, p.qb, p.qa, 5, predicted_payload);
  predicted_payload.resize(predicted.payload_size);
  ASSERT_EQ(read_frame_info(predicted_payload)->prediction, Prediction::previous);
  EXPECT_EQ(key.header.kind, FrameKind::keyframe);
  EXPECT_EQ(key.header.predicted_from, 5u);
  EXPECT_EQ(predicted.header.kind, FrameKind::predicted);
  EXPECT_EQ(predicted.header.predicted_from, 5u);
  std::vector<std::int32_t> out(p.q0.size());
  ASSERT_TRUE(decoder->decode(key.header, key_payload, {}, out)->checksum_matches);
  ASSERT_TRUE(decoder->decode(predicted.header, predicted_payload, p.qa, out)->checksum_matches);

  FrameHeader h = predicted.header;
  h.kind = FrameKind::keyframe;
  EXPECT_FALSE(decoder->decode(h, predicted_payload, p.qa, out).ok())
      << "a keyframe that needs a reference";
  h = predicted.header;
  h.predicted_from = 6;
  EXPECT_FALSE(decoder->decode(h, predicted_payload, p.qa, out).ok()) << "predicted from itself";
  h = key.header;
  h.predicted_from = 3;
  EXPECT_FALSE(decoder->decode(h, key_payload, {}, out).ok()) << "a reference it does not use";
  h = key.header;
  h.checksum ^= 1;
  const auto mismatch = decoder->decode(h, key_payload, {}, out);
  ASSERT_TRUE(mismatch.ok());
  EXPECT_FALSE(mismatch->checksum_matches);
  // Reordered: a predicted frame decoded against the wrong reference decodes
  // but fails its checksum.
  const auto reordered = decoder->decode(predicted.header, predicted_payload, p.qb, out);
  ASSERT_TRUE(reordered.ok());
  EXPECT_FALSE(reordered->checksum_matches);
  Bytes buf(frame_bound(n, 1));
  EXPECT_FALSE(encoder.encode(6, p.qb, p.qa, 6, buf).ok()) << "a reference that is not earlier";
}

}  // namespace
}  // namespace lungstream::codec
