// Sections: the length-prefixed, optionally zstd-compressed byte blocks that
// the topology, basis and frame formats are built from, plus varints.
//
// Section layout: method u8 (0 raw, 1 zstd) | content_size u32 |
//   raw:  content_size bytes
//   zstd: stored_size u32 | stored_size bytes (one or more zstd frames that
//         decompress to exactly content_size bytes)
#pragma once

#include <zstd.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "bytes.h"
#include "lungstream/result.h"

namespace lungstream::codec::detail {

struct CCtxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct DCtxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};
using CCtxPtr = std::unique_ptr<ZSTD_CCtx, CCtxDeleter>;
using DCtxPtr = std::unique_ptr<ZSTD_DCtx, DCtxDeleter>;
CCtxPtr make_cctx();  // throws std::bad_alloc when zstd cannot allocate
DCtxPtr make_dctx();

inline constexpr int kZstdLevel = 3;

// Worst-case size of a section with content_size bytes of content.
std::size_t section_bound(std::size_t content_size);

// Appends a section holding content, zstd-compressed when that is smaller.
// Returns false when out lacks space (section_bound(content.size()) suffices).
bool write_section(ByteWriter& out, std::span<const std::uint8_t> content, ZSTD_CCtx* cctx);

// Reads a section whose content may be at most max_content bytes; a larger
// declared size is an error before anything is allocated. The returned view
// points into the input (raw) or into scratch (zstd), valid until either
// changes. `what` names the section in errors.
Result<std::span<const std::uint8_t>> read_section(ByteReader& in, std::size_t max_content,
                                                   std::vector<std::uint8_t>& scratch,
                                                   ZSTD_DCtx* dctx, std::string_view what);

// Varints: 7 bits per byte, low first, at most 10 bytes.
inline constexpr std::size_t kMaxVarintBytes = 10;

inline std::size_t put_varint(std::uint8_t* p, std::uint64_t v) {
  std::size_t n = 0;
  while (v >= 0x80) {
    p[n++] = static_cast<std::uint8_t>(v | 0x80);
    v >>= 7;
  }
  p[n++] = static_cast<std::uint8_t>(v);
  return n;
}

// Returns false for a truncated or over-long varint (more than 64 bits).
inline bool get_varint(const std::uint8_t*& p, const std::uint8_t* end, std::uint64_t& v) {
  v = 0;
  for (unsigned shift = 0; shift < 64; shift += 7) {
    if (p == end) return false;
    const std::uint8_t b = *p++;
    if (shift == 63 && b > 1) return false;
    v |= std::uint64_t{b & 0x7Fu} << shift;
    if (b < 0x80) return true;
  }
  return false;
}

inline std::uint64_t zigzag(std::int64_t v) {
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
inline std::int64_t unzigzag(std::uint64_t u) {
  return static_cast<std::int64_t>(u >> 1) ^ -static_cast<std::int64_t>(u & 1);
}

}  // namespace lungstream::codec::detail
