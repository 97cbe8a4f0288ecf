// Decompression bombs: a stream description of a few kilobytes whose
// topology or basis claims (and zstd would expand to) millions of entries is
// refused before the decoder allocates for it (by the decoder's limits and
// the basis's expansion bound), while a real mesh of a million vertices
// passes. ctest runs each test in a process of its own, so
// the peak resident size tells what one decode cost.
#include <gtest/gtest.h>
#include <zstd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "lungstream/codec/codec.h"
#include "synthetic.h"

namespace lungstream::codec {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::size_t peak_rss_kib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6));
  return 0;
}

void put_u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

// A zstd section (method 1) whose content is `content_size` zero bytes.
void put_zero_section(Bytes& b, std::uint32_t content_size) {
  const Bytes zeros(content_size, 0);
  Bytes z(ZSTD_compressBound(zeros.size()));
  const std::size_t n = ZSTD_compress(z.data(), z.size(), zeros.data(), zeros.size(), 19);
  ASSERT_FALSE(ZSTD_isError(n));
  b.push_back(1);
  put_u32(b, content_size);
  put_u32(b, static_cast<std::uint32_t>(n));
  b.insert(b.end(), z.begin(), z.begin() + static_cast<std::ptrdiff_t>(n));
}

// A topology header claiming `triangles` triangles over `vertices`, whose
// index stream is as long as meshoptimizer needs for them, all zeros.
Bytes topology_bomb(std::uint32_t vertices, std::uint32_t triangles) {
  Bytes b = {kFormatVersion};
  put_u32(b, vertices);
  put_u32(b, triangles);
  put_zero_section(b, triangles + 17);
  return b;
}

StreamParams params_for(std::span<const std::uint8_t> topology, std::uint32_t vertices,
                        std::uint32_t triangles) {
  StreamParams p;
  p.vertex_count = vertices;
  p.triangle_count = triangles;
  p.topology = topology;
  return p;
}

TEST(DecompressionBomb, ATopologyBeyondTheDecodersTriangleLimitIsRefusedBeforeAllocating) {
  const std::uint32_t triangles = 20'000'000;
  const Bytes bomb = topology_bomb(1'000'000, triangles);
  ASSERT_LT(bomb.size(), 16'000u) << "a bomb is small";
  StreamParams p = params_for(bomb, 1'000'000, triangles);
  p.limits.max_triangles = 8'000'000;  // what a client allows (the SDK's default)
  const std::size_t before = peak_rss_kib();
  const Result<StreamDecoder> d = StreamDecoder::create(p);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("limit"), std::string::npos) << d.error().message;
  EXPECT_LT(peak_rss_kib() - before, std::size_t{32} << 10)
      << "KiB spent on what the bomb claims";
}

// At exactly the SDK's default max_triangles the claim passes the limits, so
// the indices are allocated (12 bytes a triangle) before the all-zero
// topology is refused. Pages the decoder never writes cost no memory; a
// topology that decodes in full (a regular mesh compresses that well) would
// write all 96 MiB, the cost a StreamInfo may still cause at this limit.
TEST(DecompressionBomb, ATopologyAtTheTriangleLimitIsRefusedAtABoundedCost) {
  const std::uint32_t triangles = 1u << 23;  // ClientOptions::max_triangles' default
  const Bytes bomb = topology_bomb(1'000'000, triangles);
  ASSERT_LT(bomb.size(), 16'000u) << "a bomb is small";
  StreamParams p = params_for(bomb, 1'000'000, triangles);
  p.limits.max_triangles = triangles;
  const std::size_t before = peak_rss_kib();
  const auto started = std::chrono::steady_clock::now();
  const Result<StreamDecoder> d = StreamDecoder::create(p);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  EXPECT_FALSE(d.ok());
  const std::size_t cost = peak_rss_kib() - before;
  std::printf("a %zu-byte topology claiming %u triangles: refused after %.0f ms, peak +%zu KiB\n",
              bomb.size(), triangles, ms, cost);
  // The indices themselves (96 MiB) plus the decompressed stream (8 MiB).
  EXPECT_LT(cost, std::size_t{128} << 10) << "KiB spent on what the bomb claims";
}

TEST(DecompressionBomb, TheCallersMaximaAreCheckedFirst) {
  const test::Surface s = test::sphere(8, 16);
  Bytes topology(topology_bound(s.indices.size(), s.vertex_count()));
  topology.resize(*encode_topology(s.indices, s.vertex_count(), topology));
  const auto triangles = static_cast<std::uint32_t>(s.indices.size() / 3);
  StreamParams p = params_for(topology, s.vertex_count(), triangles);
  ASSERT_TRUE(StreamDecoder::create(p).ok());
  p.limits.max_triangles = triangles - 1;
  EXPECT_FALSE(StreamDecoder::create(p).ok());
  p.limits.max_triangles = triangles;
  p.limits.max_vertices = s.vertex_count() - 1;
  EXPECT_FALSE(StreamDecoder::create(p).ok());
}

TEST(DecompressionBomb, VerticesNoTriangleUsesAreRefused) {
  const test::Surface s = test::sphere(8, 16);
  Bytes topology(topology_bound(s.indices.size(), 1'000'000));
  topology.resize(*encode_topology(s.indices, 1'000'000, topology));
  const auto triangles = static_cast<std::uint32_t>(s.indices.size() / 3);
  const Result<StreamDecoder> d = StreamDecoder::create(params_for(topology, 1'000'000, triangles));
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("used by none"), std::string::npos) << d.error().message;
}

TEST(DecompressionBomb, ABasisClaimingMoreThanItsBytesCarryIsRefused) {
  const test::Surface s = test::sphere(200, 250);  // 50250 vertices
  const std::uint32_t n = s.vertex_count();
  Bytes topology(topology_bound(s.indices.size(), n));
  topology.resize(*encode_topology(s.indices, n, topology));
  Bytes basis = {kFormatVersion};
  put_u32(basis, n);
  basis.push_back(kMaxBasisFields);
  basis.push_back(0);  // fraction bits
  for (std::uint32_t k = 0; k <= kMaxBasisFields; ++k) put_zero_section(basis, 12 * n + 64);
  StreamParams p = params_for(topology, n, static_cast<std::uint32_t>(s.indices.size() / 3));
  p.basis = basis;
  const Result<StreamDecoder> d = StreamDecoder::create(p);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("times their size"), std::string::npos) << d.error().message;
}

TEST(DecompressionBomb, AMillionVertexMeshsBasisIsWellWithinTheExpansionLimit) {
  // A regular sphere's topology compresses thousands of times (so only the
  // triangle limit bounds a topology); its basis does not.
  const test::Surface s = test::sphere(1000, 1000);
  const std::uint32_t n = s.vertex_count();
  Bytes topology(topology_bound(s.indices.size(), n));
  topology.resize(*encode_topology(s.indices, n, topology));
  const Result<Grid> grid = grid_around(s.rest, 0.1);
  ASSERT_TRUE(grid.ok());
  const std::span<const float> fields[] = {s.field, s.field2};
  const Result<Basis> basis = make_basis(*grid, s.rest, fields);
  ASSERT_TRUE(basis.ok());
  Bytes basis_bytes(basis_bound(n, 2));
  basis_bytes.resize(*encode_basis(*basis, basis_bytes));
  const double basis_ratio = static_cast<double>(3 * std::size_t{n} * 3 * sizeof(std::int32_t)) /
                             static_cast<double>(basis_bytes.size());
  EXPECT_LT(basis_ratio, kMaxBasisExpansion / 4.0);
  StreamParams p = params_for(topology, n, static_cast<std::uint32_t>(s.indices.size() / 3));
  p.grid = *grid;
  p.basis = basis_bytes;
  const Result<StreamDecoder> d = StreamDecoder::create(p);
  EXPECT_TRUE(d.ok()) << d.error().message;
  std::printf("a %u-vertex sphere's basis decodes to %.1f times its bytes (limit %zu)\n", n,
              basis_ratio, kMaxBasisExpansion);
}

}  // namespace
}  // namespace lungstream::codec
