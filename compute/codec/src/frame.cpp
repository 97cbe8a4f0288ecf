// Frame payloads: version u8 | prediction u8 | vertex_count u32 | body.
//   none:     positions section
//   basis:    field_count u8 | field_count x coefficient i32 | residual block
//   previous: residual block (against the reference frame)
#include <algorithm>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "lungstream/codec/codec.h"
#include "positions.h"
#include "prediction.h"
#include "residual.h"
#include "xxh64_stream.h"

namespace lungstream::codec {

using detail::ByteReader;
using detail::ByteWriter;

namespace {
constexpr std::size_t kFrameHeaderBytes = 6;

void check_setup(std::uint32_t vertex_count, const Basis* basis) {
  if (vertex_count == 0 || vertex_count > kMaxVertexCount)
    throw std::invalid_argument("frame codec: vertex count " + std::to_string(vertex_count) +
                                " is outside [1, " + std::to_string(kMaxVertexCount) + "]");
  if (basis && basis->vertex_count() != vertex_count)
    throw std::invalid_argument("frame codec: the basis has " +
                                std::to_string(basis->vertex_count()) + " vertices, the stream " +
                                std::to_string(vertex_count));
}

void put_header(ByteWriter& w, Prediction prediction, std::uint32_t vertex_count) {
  w.put_u8(kFormatVersion);
  w.put_u8(static_cast<std::uint8_t>(prediction));
  w.put_u32(vertex_count);
}
}  // namespace

std::size_t frame_bound(std::uint32_t vertex_count, std::uint32_t field_count) {
  const std::size_t intra = detail::positions_section_bound(vertex_count);
  const std::size_t predicted = 1 + 4 * std::size_t{field_count} +
                                detail::residual_block_bound(std::size_t{vertex_count} * 3);
  return kFrameHeaderBytes + std::max(intra, predicted);
}

Result<FrameInfo> read_frame_info(std::span<const std::uint8_t> payload) {
  ByteReader r(payload);
  std::uint8_t version = 0, prediction = 0;
  FrameInfo info;
  if (!r.get_u8(version) || !r.get_u8(prediction) || !r.get_u32(info.vertex_count))
    return parse_error("frame: truncated header (" + std::to_string(payload.size()) + " bytes)");
  if (version != kFormatVersion)
    return parse_error("frame: format version " + std::to_string(version) +
                       " is not the supported " + std::to_string(kFormatVersion));
  if (prediction > static_cast<std::uint8_t>(Prediction::previous))
    return parse_error("frame: unknown prediction " + std::to_string(prediction));
  if (info.vertex_count == 0 || info.vertex_count > kMaxVertexCount)
    return parse_error("frame: vertex count " + std::to_string(info.vertex_count) +
                       " is outside [1, " + std::to_string(kMaxVertexCount) + "]");
  info.prediction = static_cast<Prediction>(prediction);
  return info;
}

// ---------------------------------------------------------------------------

struct FrameEncoder::State {
  std::uint32_t vertex_count;
  const Basis* basis;
  std::optional<detail::CoefficientFit> fit;
  detail::CCtxPtr cctx = detail::make_cctx();
  std::vector<std::int32_t> block_prediction =
      std::vector<std::int32_t>(detail::kBlockValues);
  std::vector<std::int32_t> coefficients;
  std::vector<std::uint8_t> scratch;      // pair stream or vertex stream
  std::vector<std::uint8_t> alternative;  // a second candidate
  std::uint32_t nonzero = 0;
  std::size_t basis_candidate(std::span<const std::int32_t> q, detail::Xxh64Stream* hash);
};

FrameEncoder::FrameEncoder(std::uint32_t vertex_count, const Basis* basis) {
  check_setup(vertex_count, basis);
  state_ = std::make_unique<State>();
  state_->vertex_count = vertex_count;
  state_->basis = basis;
  if (basis) state_->fit.emplace(*basis);
}
FrameEncoder::~FrameEncoder() = default;
FrameEncoder::FrameEncoder(FrameEncoder&&) noexcept = default;
FrameEncoder& FrameEncoder::operator=(FrameEncoder&&) noexcept = default;

namespace {

// A residual stream this small (bytes per value) is as good as it gets: the
// encoder does not try the other prediction.
constexpr double kGoodEnoughStreamBytesPerValue = 1.0 / 32;

void write_basis_header(ByteWriter& w, std::uint32_t vertex_count,
                        std::span<const std::int32_t> c) {
  put_header(w, Prediction::basis, vertex_count);
  w.put_u8(static_cast<std::uint8_t>(c.size()));
  for (std::int32_t v : c) w.put_i32(v);
}

// The pair stream of q against a prediction made block by block:
// predict(first, count) returns the prediction of the values first.., and q
// is hashed on the way when asked.
template <class Predict>
std::size_t residual_by_blocks(std::span<const std::int32_t> q, std::vector<std::uint8_t>& stream,
                               std::uint32_t& nonzero, detail::Xxh64Stream* hash, Predict predict) {
  detail::ResidualStreamWriter writer(stream, q.size());
  for (std::size_t first = 0; first < q.size(); first += detail::kBlockValues) {
    const std::size_t count = std::min(detail::kBlockValues, q.size() - first);
    const std::span<const std::int32_t> block = q.subspan(first, count);
    writer.add(first, block, predict(first, count));
    if (hash) hash->update(block);
  }
  nonzero = writer.nonzero();
  return writer.bytes();
}

// The pair stream of q against the reference frame.
std::size_t residual_against(std::span<const std::int32_t> q,
                             std::span<const std::int32_t> reference,
                             std::vector<std::uint8_t>& stream, std::uint32_t& nonzero,
                             detail::Xxh64Stream* hash) {
  return residual_by_blocks(q, stream, nonzero, hash, [&](std::size_t first, std::size_t count) {
    return reference.subspan(first, count);
  });
}

}  // namespace

// The basis candidate: coefficients (q hashed in the fit's pass), then the
// pair stream in s.scratch, each block predicted into a cache-sized buffer
// just before its residual is taken.
std::size_t FrameEncoder::State::basis_candidate(std::span<const std::int32_t> q,
                                                 detail::Xxh64Stream* hash) {
  coefficients = fit->fit(q, hash);
  return residual_by_blocks(q, scratch, nonzero, nullptr, [&](std::size_t first, std::size_t count) {
    const std::span<std::int32_t> predicted(block_prediction.data(), count);
    detail::predict_from_basis(*basis, coefficients, first, predicted);
    return std::span<const std::int32_t>(predicted);
  });
}

Result<std::size_t> FrameEncoder::encode_keyframe(std::span<const std::int32_t> q,
                                                  std::span<std::uint8_t> out,
                                                  std::uint64_t* checksum) {
  State& s = *state_;
  const std::size_t k_count = s.basis ? s.basis->field_count() : 0;
  if (q.size() != std::size_t{s.vertex_count} * 3)
    return invalid_argument("encode_keyframe: " + std::to_string(q.size()) +
                            " coordinates, the stream has " + std::to_string(s.vertex_count) +
                            " vertices");
  if (out.size() < frame_bound(s.vertex_count, static_cast<std::uint32_t>(k_count)))
    return invalid_argument("encode_keyframe: output smaller than frame_bound()");
  const std::size_t n = q.size();
  std::size_t basis_size = 0;
  if (s.basis) {
    // From the basis, a keyframe is usually far smaller than intra; when its
    // residual is already tiny, skip the (costly) intra candidate.
    detail::Xxh64Stream hash;
    const std::size_t stream_bytes = s.basis_candidate(q, &hash);
    if (checksum) *checksum = hash.digest();
    const bool good_enough = static_cast<double>(stream_bytes) <=
                             kGoodEnoughStreamBytesPerValue * static_cast<double>(n);
    if (!good_enough) s.alternative.resize(out.size());
    ByteWriter b(good_enough ? out : std::span<std::uint8_t>(s.alternative));
    write_basis_header(b, s.vertex_count, s.coefficients);
    if (!detail::write_residual_block(b, s.nonzero, {s.scratch.data(), stream_bytes}, s.cctx.get()))
      throw std::logic_error("frame encoder: frame_bound() too small");
    if (good_enough) return b.size();
    basis_size = b.size();
  } else if (checksum) {
    *checksum = codec::checksum(q);
  }
  ByteWriter w(out);
  put_header(w, Prediction::none, s.vertex_count);
  if (!detail::write_positions(w, q, s.scratch, s.cctx.get()))
    throw std::logic_error("frame encoder: frame_bound() too small");
  if (!s.basis || basis_size >= w.size()) return w.size();
  std::memcpy(out.data(), s.alternative.data(), basis_size);
  return basis_size;
}

Result<std::size_t> FrameEncoder::encode_predicted(std::span<const std::int32_t> q,
                                                   std::span<const std::int32_t> reference,
                                                   std::span<std::uint8_t> out,
                                                   std::uint64_t* checksum) {
  State& s = *state_;
  const std::size_t n = std::size_t{s.vertex_count} * 3;
  const std::size_t k_count = s.basis ? s.basis->field_count() : 0;
  if (q.size() != n || reference.size() != n)
    return invalid_argument("encode_predicted: frame or reference size is not 3 x " +
                            std::to_string(s.vertex_count));
  if (out.size() < frame_bound(s.vertex_count, static_cast<std::uint32_t>(k_count)))
    return invalid_argument("encode_predicted: output smaller than frame_bound()");
  ByteWriter w(out);
  detail::Xxh64Stream hash;
  detail::Xxh64Stream* const hashing = checksum ? &hash : nullptr;
  if (s.basis) {
    const std::size_t basis_bytes = s.basis_candidate(q, hashing);
    if (checksum) *checksum = hash.digest();
    bool use_basis =
        static_cast<double>(basis_bytes) <= kGoodEnoughStreamBytesPerValue * static_cast<double>(n);
    if (!use_basis) {
      // Compare with the previous frame's stream (raw sizes: zstd rarely
      // changes which of two pair streams is smaller).
      std::uint32_t previous_nonzero = 0;
      const std::size_t previous_bytes =
          residual_against(q, reference, s.alternative, previous_nonzero, nullptr);
      use_basis = basis_bytes + 4 * k_count <= previous_bytes;
      if (!use_basis) {
        put_header(w, Prediction::previous, s.vertex_count);
        if (!detail::write_residual_block(w, previous_nonzero,
                                          {s.alternative.data(), previous_bytes}, s.cctx.get()))
          throw std::logic_error("frame encoder: frame_bound() too small");
        return w.size();
      }
    }
    write_basis_header(w, s.vertex_count, s.coefficients);
    if (!detail::write_residual_block(w, s.nonzero, {s.scratch.data(), basis_bytes}, s.cctx.get()))
      throw std::logic_error("frame encoder: frame_bound() too small");
    return w.size();
  }
  std::uint32_t nonzero = 0;
  const std::size_t bytes = residual_against(q, reference, s.scratch, nonzero, hashing);
  if (checksum) *checksum = hash.digest();
  put_header(w, Prediction::previous, s.vertex_count);
  if (!detail::write_residual_block(w, nonzero, {s.scratch.data(), bytes}, s.cctx.get()))
    throw std::logic_error("frame encoder: frame_bound() too small");
  return w.size();
}

// ---------------------------------------------------------------------------

struct FrameDecoder::State {
  std::uint32_t vertex_count;
  const Basis* basis;
  detail::DCtxPtr dctx = detail::make_dctx();
  std::vector<std::uint8_t> scratch;
};

FrameDecoder::FrameDecoder(std::uint32_t vertex_count, const Basis* basis) {
  check_setup(vertex_count, basis);
  state_ = std::make_unique<State>();
  state_->vertex_count = vertex_count;
  state_->basis = basis;
}
FrameDecoder::~FrameDecoder() = default;
FrameDecoder::FrameDecoder(FrameDecoder&&) noexcept = default;
FrameDecoder& FrameDecoder::operator=(FrameDecoder&&) noexcept = default;

namespace {

// A residual block added to out block by block: fill(first, block) puts the
// prediction of the values first.. into block, then the block's residuals
// are added and, when asked, the block is hashed while it is in cache.
template <class Fill>
Status decode_by_blocks(ByteReader& r, std::span<std::int32_t> out, std::vector<std::uint8_t>& scratch,
                        ZSTD_DCtx* dctx, detail::Xxh64Stream* hash, Fill fill) {
  detail::ResidualReader reader;
  if (Status st = reader.start(r, out.size(), scratch, dctx); !st) return st;
  for (std::size_t first = 0; first < out.size(); first += detail::kBlockValues) {
    const std::size_t count = std::min(detail::kBlockValues, out.size() - first);
    const std::span<std::int32_t> block = out.subspan(first, count);
    fill(first, block);
    if (Status st = reader.apply_until(out, first + count); !st) return st;
    if (hash) hash->update(std::span<const std::int32_t>(block));
  }
  return reader.finish();
}

bool overlap(std::span<const std::int32_t> a, std::span<const std::int32_t> b) {
  return a.data() < b.data() + b.size() && b.data() < a.data() + a.size();
}

}  // namespace

Status FrameDecoder::decode(std::span<const std::uint8_t> payload,
                            std::span<const std::int32_t> reference, std::span<std::int32_t> out,
                            std::uint64_t* checksum) {
  State& s = *state_;
  const std::size_t n = std::size_t{s.vertex_count} * 3;
  if (out.size() != n)
    return invalid_argument("frame decoder: output holds " + std::to_string(out.size()) +
                            " values, the stream needs " + std::to_string(n));
  const Result<FrameInfo> info = read_frame_info(payload);
  if (!info) return info.error();
  if (info->vertex_count != s.vertex_count)
    return parse_error("frame: vertex count " + std::to_string(info->vertex_count) +
                       " is not the stream's " + std::to_string(s.vertex_count));
  ByteReader r(payload.subspan(kFrameHeaderBytes));
  detail::Xxh64Stream hash;
  detail::Xxh64Stream* const hashing = checksum ? &hash : nullptr;
  switch (info->prediction) {
    case Prediction::none:
      if (Status st = detail::read_positions(r, out, s.scratch, s.dctx.get(), "frame positions");
          !st)
        return st;
      if (hashing) hashing->update(std::span<const std::int32_t>(out));
      break;
    case Prediction::basis: {
      if (!s.basis) return parse_error("frame: predicted from a basis, but the stream has none");
      std::uint8_t k_count = 0;
      if (!r.get_u8(k_count)) return parse_error("frame: truncated coefficients");
      if (k_count != s.basis->field_count())
        return parse_error("frame: " + std::to_string(k_count) + " coefficients for a basis of " +
                           std::to_string(s.basis->field_count()) + " fields");
      std::int32_t c[kMaxBasisFields] = {};
      for (std::size_t k = 0; k < k_count; ++k)
        if (!r.get_i32(c[k])) return parse_error("frame: truncated coefficients");
      const std::span<const std::int32_t> coefficients(c, k_count);
      const auto predict = [&](std::size_t first, std::span<std::int32_t> block) {
        detail::predict_from_basis(*s.basis, coefficients, first, block);
      };
      if (Status st = decode_by_blocks(r, out, s.scratch, s.dctx.get(), hashing, predict); !st)
        return st;
      break;
    }
    case Prediction::previous:
      if (reference.size() != n)
        return invalid_argument("frame decoder: the frame needs a reference frame of " +
                                std::to_string(n) + " values, got " +
                                std::to_string(reference.size()));
      // In place when reference is out; a partial overlap is copied first.
      const bool copy_by_blocks = !overlap(reference, out);
      if (!copy_by_blocks && reference.data() != out.data())
        std::memmove(out.data(), reference.data(), n * sizeof(std::int32_t));
      const auto copy = [&](std::size_t first, std::span<std::int32_t> block) {
        if (copy_by_blocks)
          std::memcpy(block.data(), reference.data() + first, block.size_bytes());
      };
      if (Status st = decode_by_blocks(r, out, s.scratch, s.dctx.get(), hashing, copy); !st)
        return st;
      break;
  }
  if (r.remaining() != 0)
    return parse_error("frame: " + std::to_string(r.remaining()) + " trailing bytes");
  if (checksum) *checksum = hash.digest();
  return Ok{};
}

}  // namespace lungstream::codec
