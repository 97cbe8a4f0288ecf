// Residual blocks: the exact difference between a frame and its prediction.
//
// Layout: nonzero_count u32 | section whose content is nonzero_count pairs
// (zero run varint, zigzag value varint), in order over the 3 * vertex_count
// values; values after the last pair are zero.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "section.h"

namespace lungstream::codec::detail {

// A value's residual beyond this is refused (no valid frame needs more).
inline constexpr std::int64_t kMaxResidual = std::int64_t{1} << 33;
// Bytes of one pair at most as the encoder writes it.
inline constexpr std::size_t kMaxPairBytes = 9;

std::size_t residual_block_bound(std::size_t value_count);

// Builds the pair stream of q - prediction into stream (resized as needed)
// and returns its size in bytes; nonzero receives the number of pairs.
std::size_t build_residual_stream(std::span<const std::int32_t> q,
                                  std::span<const std::int32_t> prediction,
                                  std::vector<std::uint8_t>& stream, std::uint32_t& nonzero);

// Writes a residual block around a pair stream from build_residual_stream.
// Returns false when out lacks space.
bool write_residual_block(ByteWriter& out, std::uint32_t nonzero,
                          std::span<const std::uint8_t> stream, ZSTD_CCtx* cctx);

// Adds a residual block to values (which hold the prediction on entry).
Status apply_residual(ByteReader& in, std::span<std::int32_t> values,
                      std::vector<std::uint8_t>& scratch, ZSTD_DCtx* dctx);

}  // namespace lungstream::codec::detail
