// Residual blocks: the exact difference between a frame and its prediction.
//
// Layout: nonzero_count u32 | section whose content is nonzero_count pairs
// (zero run varint, zigzag value varint), in order over the 3 * vertex_count
// values; values after the last pair are zero.
//
// Both directions work block by block over the values, so the encoder and
// decoder can predict (and hash) a cache-sized block and code its residual
// before moving on, instead of a pass over the whole frame for each step.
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
// Values per block of the block-wise passes: 16 KB of int32, a multiple of
// every vector step and of XXH64's 32-byte stripe.
inline constexpr std::size_t kBlockValues = 4096;

std::size_t residual_block_bound(std::size_t value_count);

// Builds the pair stream of q - prediction, one block of values after
// another, into a caller's buffer (resized to the worst case on start).
class ResidualStreamWriter {
 public:
  ResidualStreamWriter(std::vector<std::uint8_t>& stream, std::size_t value_count);
  // q and prediction are the values first, first + 1, ... of the frame, in
  // order after the previous add's.
  void add(std::size_t first, std::span<const std::int32_t> q,
           std::span<const std::int32_t> prediction);
  std::size_t bytes() const;
  std::uint32_t nonzero() const { return count_; }

 private:
  std::uint8_t* begin_;
  std::uint8_t* p_;
  std::uint32_t count_ = 0;
  std::size_t last_ = 0;  // index after the previous nonzero value
};

// Writes a residual block around a pair stream from ResidualStreamWriter.
// Returns false when out lacks space.
bool write_residual_block(ByteWriter& out, std::uint32_t nonzero,
                          std::span<const std::uint8_t> stream, ZSTD_CCtx* cctx);

// Reads a residual block and adds it to a frame's values (which hold the
// prediction), block by block in order: start, then apply_until for rising
// ends, then finish. Each step returns a parse error for a malformed block.
class ResidualReader {
 public:
  Status start(ByteReader& in, std::size_t value_count, std::vector<std::uint8_t>& scratch,
               ZSTD_DCtx* dctx);
  // Adds every residual of an index below end to values (the whole frame).
  Status apply_until(std::span<std::int32_t> values, std::size_t end);
  // Checks nothing is left over once every value has been applied.
  Status finish() const;

 private:
  const std::uint8_t* p_ = nullptr;
  const std::uint8_t* end_ = nullptr;
  std::uint32_t pairs_left_ = 0;
  std::size_t value_count_ = 0;
  std::size_t next_ = 0;  // first index the next run may start at
  bool has_pending_ = false;  // a pair read whose index lies past the last end
  std::size_t pending_index_ = 0;
  std::int64_t pending_value_ = 0;
  Status read_pair();
};

}  // namespace lungstream::codec::detail
