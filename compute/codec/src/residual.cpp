#include "residual.h"

#include <limits>
#include <string>

namespace lungstream::codec::detail {

std::size_t residual_block_bound(std::size_t value_count) {
  return 4 + section_bound(value_count * kMaxPairBytes);
}

std::size_t build_residual_stream(std::span<const std::int32_t> q,
                                  std::span<const std::int32_t> prediction,
                                  std::vector<std::uint8_t>& stream, std::uint32_t& nonzero) {
  if (stream.size() < q.size() * kMaxPairBytes) stream.resize(q.size() * kMaxPairBytes);
  std::uint8_t* p = stream.data();
  std::uint32_t count = 0;
  std::size_t last = 0;  // index after the previous nonzero value
  // Most residuals are zero: blocks of 16 equal values are skipped with one
  // vectorized comparison.
  constexpr std::size_t kSkip = 16;
  const auto put = [&](std::size_t i) {
    const std::int64_t r = std::int64_t{q[i]} - prediction[i];
    if (r == 0) return;
    p += put_varint(p, i - last);
    p += put_varint(p, zigzag(r));
    last = i + 1;
    ++count;
  };
  std::size_t i = 0;
  for (; i + kSkip <= q.size(); i += kSkip) {
    std::int32_t differ = 0;
    for (std::size_t k = 0; k < kSkip; ++k) differ |= q[i + k] ^ prediction[i + k];
    if (differ == 0) continue;
    for (std::size_t k = 0; k < kSkip; ++k) put(i + k);
  }
  for (; i < q.size(); ++i) put(i);
  nonzero = count;
  return static_cast<std::size_t>(p - stream.data());
}

bool write_residual_block(ByteWriter& out, std::uint32_t nonzero,
                          std::span<const std::uint8_t> stream, ZSTD_CCtx* cctx) {
  return out.put_u32(nonzero) && write_section(out, stream, cctx);
}

Status apply_residual(ByteReader& in, std::span<std::int32_t> values,
                      std::vector<std::uint8_t>& scratch, ZSTD_DCtx* dctx) {
  std::uint32_t nonzero = 0;
  if (!in.get_u32(nonzero)) return parse_error("frame residual: truncated");
  if (nonzero > values.size())
    return parse_error("frame residual: " + std::to_string(nonzero) + " nonzero values for " +
                       std::to_string(values.size()) + " coordinates");
  const auto stream =
      read_section(in, std::size_t{nonzero} * 2 * kMaxVarintBytes, scratch, dctx, "frame residual");
  if (!stream) return stream.error();
  const std::uint8_t* p = stream->data();
  const std::uint8_t* const end = p + stream->size();
  std::size_t next = 0;  // first index the next run may start at
  for (std::uint32_t j = 0; j < nonzero; ++j) {
    std::uint64_t run = 0, coded = 0;
    if (!get_varint(p, end, run) || !get_varint(p, end, coded))
      return parse_error("frame residual: truncated pair stream");
    if (run >= values.size() - next)
      return parse_error("frame residual: a run passes the end of the frame");
    const std::size_t i = next + static_cast<std::size_t>(run);
    const std::int64_t r = unzigzag(coded);
    if (r > kMaxResidual || r < -kMaxResidual)
      return parse_error("frame residual: value out of range");
    const std::int64_t v = std::int64_t{values[i]} + r;
    if (v < std::numeric_limits<std::int32_t>::min() ||
        v > std::numeric_limits<std::int32_t>::max())
      return parse_error("frame residual: reconstructed coordinate outside int32");
    values[i] = static_cast<std::int32_t>(v);
    next = i + 1;
  }
  if (p != end)
    return parse_error("frame residual: " + std::to_string(end - p) +
                       " trailing bytes in the pair stream");
  return Ok{};
}

}  // namespace lungstream::codec::detail
