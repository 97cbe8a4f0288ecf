// XXH64 (seed 0), written from the published xxHash specification, so that
// clients in any language can verify frames with a stock xxHash library.
#include <algorithm>
#include <bit>
#include <cstring>

#include "lungstream/codec/codec.h"
#include "xxh64_stream.h"

namespace lungstream::codec {
namespace {

// The loads below read native order; the wire is little-endian.
static_assert(std::endian::native == std::endian::little,
              "xxh64 and checksum read memory directly; add byte swaps for big endian");

constexpr std::uint64_t kP1 = 0x9E3779B185EBCA87ull;
constexpr std::uint64_t kP2 = 0xC2B2AE3D27D4EB4Full;
constexpr std::uint64_t kP3 = 0x165667B19E3779F9ull;
constexpr std::uint64_t kP4 = 0x85EBCA77C2B2AE63ull;
constexpr std::uint64_t kP5 = 0x27D4EB2F165667C5ull;

std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
std::uint32_t load32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

std::uint64_t round(std::uint64_t acc, std::uint64_t lane) {
  return std::rotl(acc + lane * kP2, 31) * kP1;
}
std::uint64_t merge(std::uint64_t acc, std::uint64_t v) { return (acc ^ round(0, v)) * kP1 + kP4; }

void stripe(std::uint64_t* lanes, const std::uint8_t* p) {
  for (int j = 0; j < 4; ++j) lanes[j] = round(lanes[j], load64(p + 8 * j));
}

}  // namespace

namespace detail {

Xxh64Stream::Xxh64Stream() : lanes_{kP1 + kP2, kP2, 0, 0 - kP1} {}

void Xxh64Stream::update(std::span<const std::uint8_t> bytes) {
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  total_ += n;
  if (pending_size_ > 0) {
    const std::size_t take = std::min(n, kStripe - pending_size_);
    std::memcpy(pending_ + pending_size_, p, take);
    pending_size_ += take;
    p += take;
    n -= take;
    if (pending_size_ < kStripe) return;
    stripe(lanes_, pending_);
    pending_size_ = 0;
  }
  // The lanes in locals: the stripes are the hash's whole cost.
  std::uint64_t v1 = lanes_[0], v2 = lanes_[1], v3 = lanes_[2], v4 = lanes_[3];
  for (; n >= kStripe; p += kStripe, n -= kStripe) {
    v1 = round(v1, load64(p));
    v2 = round(v2, load64(p + 8));
    v3 = round(v3, load64(p + 16));
    v4 = round(v4, load64(p + 24));
  }
  lanes_[0] = v1;
  lanes_[1] = v2;
  lanes_[2] = v3;
  lanes_[3] = v4;
  if (n > 0) std::memcpy(pending_, p, n);
  pending_size_ = n;
}

std::uint64_t Xxh64Stream::digest() const {
  std::uint64_t h;
  if (total_ >= kStripe) {
    const std::uint64_t* v = lanes_;
    h = std::rotl(v[0], 1) + std::rotl(v[1], 7) + std::rotl(v[2], 12) + std::rotl(v[3], 18);
    for (int j = 0; j < 4; ++j) h = merge(h, v[j]);
  } else {
    h = kP5;
  }
  h += total_;
  const std::uint8_t* p = pending_;
  const std::uint8_t* const end = pending_ + pending_size_;
  for (; end - p >= 8; p += 8) h = std::rotl(h ^ round(0, load64(p)), 27) * kP1 + kP4;
  if (end - p >= 4) {
    h = std::rotl(h ^ (std::uint64_t{load32(p)} * kP1), 23) * kP2 + kP3;
    p += 4;
  }
  for (; p < end; ++p) h = std::rotl(h ^ (std::uint64_t{*p} * kP5), 11) * kP1;
  h ^= h >> 33;
  h *= kP2;
  h ^= h >> 29;
  h *= kP3;
  h ^= h >> 32;
  return h;
}

}  // namespace detail

std::uint64_t xxh64(std::span<const std::uint8_t> bytes) {
  detail::Xxh64Stream s;
  s.update(bytes);
  return s.digest();
}

std::uint64_t checksum(std::span<const std::int32_t> q) {
  return xxh64(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(q.data()),
                                             q.size_bytes()));
}

}  // namespace lungstream::codec
