// The codec's block-wise passes (prediction, residual and checksum taken a
// cache-sized block at a time) against what whole-frame passes give: the
// same payload bytes, the same checksums, the same reconstruction, at sizes
// on both sides of the block edges.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "lungstream/codec/codec.h"
#include "cpu_paths.h"
#include "xxh64_stream.h"

namespace lungstream::codec {
namespace {

using Bytes = std::vector<std::uint8_t>;

TEST(Xxh64Stream, AnySplitOfTheBytesGivesTheWholeHash) {
  std::mt19937 rng(7);
  Bytes bytes(5000);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
  for (std::size_t size : {0u, 1u, 31u, 32u, 33u, 64u, 100u, 5000u}) {
    const std::span<const std::uint8_t> whole(bytes.data(), size);
    for (int trial = 0; trial < 20; ++trial) {
      detail::Xxh64Stream s;
      std::size_t at = 0;
      while (at < size) {
        const std::size_t piece = std::min<std::size_t>(size - at, rng() % 70);
        s.update(whole.subspan(at, piece));
        at += piece;
      }
      ASSERT_EQ(s.digest(), xxh64(whole)) << size << " bytes, trial " << trial;
    }
  }
}

// A deterministic stream of frames (integer arithmetic only, so the bytes
// are the same on every machine): an anchor, fields of about a breath's
// size, and frames that are the basis's motion plus a little noise it does
// not explain.
struct Case {
  std::vector<float> rest;
  std::vector<std::vector<float>> fields;
  std::vector<std::vector<std::int32_t>> frames;
};

Case make_case(std::uint32_t vertices, std::size_t field_count) {
  std::minstd_rand rng(vertices * 31 + static_cast<std::uint32_t>(field_count));
  const auto small = [&](int span) { return static_cast<int>(rng() % static_cast<std::uint64_t>(2 * span + 1)) - span; };
  Case c;
  const std::size_t n = std::size_t{vertices} * 3;
  c.rest.resize(n);
  for (auto& v : c.rest) v = static_cast<float>(small(800)) * 0.125f;
  c.fields.assign(field_count, std::vector<float>(n));
  for (auto& f : c.fields)
    for (auto& v : f) v = static_cast<float>(small(96)) * 0.125f;
  for (int frame = 0; frame < 4; ++frame) {
    std::vector<std::int32_t> q(n);
    for (std::size_t i = 0; i < n; ++i) {
      double p = static_cast<double>(c.rest[i]);
      for (std::size_t k = 0; k < field_count; ++k)
        p += (0.25 * (frame + 1) + 0.1 * static_cast<double>(k)) * static_cast<double>(c.fields[k][i]);
      q[i] = static_cast<std::int32_t>(std::lround(p * 10.0)) + (rng() % 5 == 0 ? small(3) : 0);
    }
    c.frames.push_back(std::move(q));
  }
  return c;
}

// XXH64 of every payload of a case: a keyframe, then three frames each
// predicted from the one before; each decoded back and checked.
std::uint64_t encode_case(const Case& c, const Basis* basis) {
  const auto vertices = static_cast<std::uint32_t>(c.rest.size() / 3);
  FrameEncoder encoder(vertices, basis);
  FrameDecoder decoder(vertices, basis);
  Bytes payload(frame_bound(vertices, basis ? basis->field_count() : 0));
  Bytes all;
  std::vector<std::int32_t> decoded(c.rest.size()), previous;
  for (std::size_t f = 0; f < c.frames.size(); ++f) {
    const std::vector<std::int32_t>& q = c.frames[f];
    std::uint64_t sum = 0, decoded_sum = 0;
    const Result<std::size_t> n = f == 0 ? encoder.encode_keyframe(q, payload, &sum)
                                         : encoder.encode_predicted(q, c.frames[f - 1], payload, &sum);
    EXPECT_TRUE(n.ok());
    if (!n.ok()) return 0;
    EXPECT_EQ(sum, checksum(q)) << "frame " << f;
    const std::span<const std::uint8_t> bytes(payload.data(), *n);
    const Status st = decoder.decode(bytes, previous, decoded, &decoded_sum);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().message);
    EXPECT_EQ(decoded, q) << "frame " << f << " is not bit-exact";
    EXPECT_EQ(decoded_sum, checksum(q)) << "frame " << f;
    all.insert(all.end(), bytes.begin(), bytes.end());
    previous = decoded;
  }
  return xxh64(all);
}

struct Golden {
  std::uint32_t vertices;
  std::size_t field_count;  // 0: no basis
  std::uint64_t payloads;   // encode_case's hash, made by the whole-frame passes
};

// 4096 values are one block: 1365 vertices are 4095 values, 1366 are 4098,
// 2731 are 8193.
const Golden kGolden[] = {
#include "block_pass_golden.inc"
};

TEST(BlockPasses, PayloadsAndChecksumsAreThoseOfWholeFramePasses) {
  const char* const path_names[] = {"portable", "avx2", "avx512"};
  std::printf("codec loops: %s\n", path_names[static_cast<int>(detail::codec_path())]);
  for (const Golden& g : kGolden) {
    const Case c = make_case(g.vertices, g.field_count);
    const Grid grid{{0.0, 0.0, 0.0}, 0.1};
    std::vector<std::span<const float>> fields(c.fields.begin(), c.fields.end());
    std::optional<Basis> basis;
    if (g.field_count > 0) {
      Result<Basis> made = make_basis(grid, c.rest, fields);
      ASSERT_TRUE(made.ok()) << made.error().message;
      basis.emplace(std::move(made).value());
    }
    const std::uint64_t got = encode_case(c, basis ? &*basis : nullptr);
    EXPECT_EQ(got, g.payloads) << g.vertices << " vertices, " << g.field_count << " fields";
  }
}

}  // namespace
}  // namespace lungstream::codec
