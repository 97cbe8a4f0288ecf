#include "residual.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <limits>
#include <string>

#include "cpu_paths.h"

namespace lungstream::codec::detail {

std::size_t residual_block_bound(std::size_t value_count) {
  return 4 + section_bound(value_count * kMaxPairBytes);
}

ResidualStreamWriter::ResidualStreamWriter(std::vector<std::uint8_t>& stream,
                                           std::size_t value_count) {
  if (stream.size() < value_count * kMaxPairBytes) stream.resize(value_count * kMaxPairBytes);
  begin_ = p_ = stream.data();
}

namespace {

// Most residuals are zero: runs of 16 equal values are skipped with one
// vector comparison. Returns the first i' >= i, stepping by kSkip, whose 16
// values differ (or the last multiple of kSkip at most n).
constexpr std::size_t kSkip = 16;

std::size_t skip_equal(const std::int32_t* q, const std::int32_t* prediction, std::size_t i,
                       std::size_t n) {
  for (; i + kSkip <= n; i += kSkip) {
    std::int32_t differ = 0;
    for (std::size_t k = 0; k < kSkip; ++k) differ |= q[i + k] ^ prediction[i + k];
    if (differ != 0) return i;
  }
  return i;
}

#ifdef LUNGSTREAM_CODEC_AVX2
__attribute__((target("avx2"))) std::size_t skip_equal_avx2(const std::int32_t* q,
                                                            const std::int32_t* prediction,
                                                            std::size_t i, std::size_t n) {
  const auto* vq = reinterpret_cast<const __m256i*>(q);
  const auto* vp = reinterpret_cast<const __m256i*>(prediction);
  for (; i + kSkip <= n; i += kSkip) {
    const std::size_t v = i / 8;
    const __m256i differ =
        _mm256_or_si256(_mm256_xor_si256(_mm256_loadu_si256(vq + v), _mm256_loadu_si256(vp + v)),
                        _mm256_xor_si256(_mm256_loadu_si256(vq + v + 1), _mm256_loadu_si256(vp + v + 1)));
    if (!_mm256_testz_si256(differ, differ)) return i;
  }
  return i;
}
#endif

}  // namespace

void ResidualStreamWriter::add(std::size_t first, std::span<const std::int32_t> q,
                               std::span<const std::int32_t> prediction) {
  std::uint8_t* p = p_;
  std::uint32_t count = count_;
  std::size_t last = last_;
  const auto put = [&](std::size_t i) {
    const std::int64_t r = std::int64_t{q[i]} - prediction[i];
    if (r == 0) return;
    p += put_varint(p, first + i - last);
    p += put_varint(p, zigzag(r));
    last = first + i + 1;
    ++count;
  };
  const std::size_t n = q.size();
  std::size_t i = 0;
  while (true) {
#ifdef LUNGSTREAM_CODEC_AVX2
    i = codec_uses_avx2() ? skip_equal_avx2(q.data(), prediction.data(), i, n)
                          : skip_equal(q.data(), prediction.data(), i, n);
#else
    i = skip_equal(q.data(), prediction.data(), i, n);
#endif
    if (i + kSkip > n) break;
    for (std::size_t k = 0; k < kSkip; ++k) put(i + k);
    i += kSkip;
  }
  for (; i < n; ++i) put(i);
  p_ = p;
  count_ = count;
  last_ = last;
}

std::size_t ResidualStreamWriter::bytes() const { return static_cast<std::size_t>(p_ - begin_); }

bool write_residual_block(ByteWriter& out, std::uint32_t nonzero,
                          std::span<const std::uint8_t> stream, ZSTD_CCtx* cctx) {
  return out.put_u32(nonzero) && write_section(out, stream, cctx);
}

Status ResidualReader::start(ByteReader& in, std::size_t value_count,
                             std::vector<std::uint8_t>& scratch, ZSTD_DCtx* dctx) {
  std::uint32_t nonzero = 0;
  if (!in.get_u32(nonzero)) return parse_error("frame residual: truncated");
  if (nonzero > value_count)
    return parse_error("frame residual: " + std::to_string(nonzero) + " nonzero values for " +
                       std::to_string(value_count) + " coordinates");
  const auto stream =
      read_section(in, std::size_t{nonzero} * 2 * kMaxVarintBytes, scratch, dctx, "frame residual");
  if (!stream) return stream.error();
  p_ = stream->data();
  end_ = p_ + stream->size();
  pairs_left_ = nonzero;
  value_count_ = value_count;
  next_ = 0;
  has_pending_ = false;
  return Ok{};
}

Status ResidualReader::read_pair() {
  std::uint64_t run = 0, coded = 0;
  if (!get_varint(p_, end_, run) || !get_varint(p_, end_, coded))
    return parse_error("frame residual: truncated pair stream");
  if (run >= value_count_ - next_)
    return parse_error("frame residual: a run passes the end of the frame");
  pending_index_ = next_ + static_cast<std::size_t>(run);
  pending_value_ = unzigzag(coded);
  if (pending_value_ > kMaxResidual || pending_value_ < -kMaxResidual)
    return parse_error("frame residual: value out of range");
  next_ = pending_index_ + 1;
  --pairs_left_;
  has_pending_ = true;
  return Ok{};
}

Status ResidualReader::apply_until(std::span<std::int32_t> values, std::size_t end) {
  while (true) {
    if (!has_pending_) {
      if (pairs_left_ == 0) return Ok{};
      if (Status s = read_pair(); !s) return s;
    }
    if (pending_index_ >= end) return Ok{};
    const std::int64_t v = std::int64_t{values[pending_index_]} + pending_value_;
    if (v < std::numeric_limits<std::int32_t>::min() ||
        v > std::numeric_limits<std::int32_t>::max())
      return parse_error("frame residual: reconstructed coordinate outside int32");
    values[pending_index_] = static_cast<std::int32_t>(v);
    has_pending_ = false;
  }
}

Status ResidualReader::finish() const {
  if (p_ != end_)
    return parse_error("frame residual: " + std::to_string(end_ - p_) +
                       " trailing bytes in the pair stream");
  return Ok{};
}

}  // namespace lungstream::codec::detail
