// Basis format: version u8 | vertex_count u32 | field_count u8 |
// fraction_bits u8 | anchor positions section | field_count field sections.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "lungstream/codec/codec.h"
#include "positions.h"
#include "prediction.h"

namespace lungstream::codec {

using detail::ByteReader;
using detail::ByteWriter;

namespace {
constexpr std::size_t kBasisHeaderBytes = 7;
// Fields are scaled so their largest value is this; see codec.h for why the
// coefficient then resolves displacements to 1/2048 of a grid step.
constexpr double kFieldScale = 1 << 18;
constexpr std::uint32_t kDefaultFractionBits = 12;
}  // namespace

Result<Basis> make_basis(const Grid& grid, std::span<const float> anchor_mm,
                         std::span<const std::span<const float>> fields_mm) {
  if (Status s = validate(grid); !s) return s.error();
  if (anchor_mm.empty() || anchor_mm.size() % 3 != 0 || anchor_mm.size() / 3 > kMaxVertexCount)
    return invalid_argument("make_basis: anchor of " + std::to_string(anchor_mm.size()) +
                            " coordinates is not 3 per vertex for 1.." +
                            std::to_string(kMaxVertexCount) + " vertices");
  if (fields_mm.empty() || fields_mm.size() > kMaxBasisFields)
    return invalid_argument("make_basis: " + std::to_string(fields_mm.size()) +
                            " fields, need 1.." + std::to_string(kMaxBasisFields));
  for (const auto& f : fields_mm)
    if (f.size() != anchor_mm.size())
      return invalid_argument("make_basis: a field's size differs from the anchor's");

  const std::size_t n = anchor_mm.size();
  double max_abs = 0.0;
  std::vector<double> grid_anchor(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double g = (static_cast<double>(anchor_mm[i]) - grid.origin_mm[i % 3]) / grid.step_mm;
    if (!std::isfinite(g)) return invalid_argument("make_basis: anchor coordinate is not finite");
    grid_anchor[i] = g;
    max_abs = std::max(max_abs, std::abs(g));
  }
  // As many fraction bits as the int32 anchor allows, at most the default.
  std::uint32_t bits = kDefaultFractionBits;
  constexpr double lim = static_cast<double>(std::numeric_limits<std::int32_t>::max() - 1);
  while (bits > 0 && std::ldexp(max_abs, static_cast<int>(bits)) + 1.0 > lim) --bits;
  if (max_abs + 1.0 > lim) return invalid_argument("make_basis: anchor outside the int32 grid");

  Basis basis;
  basis.vertex_count_ = static_cast<std::uint32_t>(n / 3);
  basis.fraction_bits_ = bits;
  basis.anchor_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    basis.anchor_[i] =
        static_cast<std::int32_t>(std::round(std::ldexp(grid_anchor[i], static_cast<int>(bits))));
  for (const auto& f : fields_mm) {
    double fmax = 0.0;
    for (float v : f) {
      if (!std::isfinite(v)) return invalid_argument("make_basis: field value is not finite");
      fmax = std::max(fmax, std::abs(static_cast<double>(v)));
    }
    // Only the direction matters: the coefficient carries the magnitude.
    const double scale = fmax > 0.0 ? kFieldScale / fmax : 0.0;
    HugePageVector<std::int32_t> fixed(n);
    for (std::size_t i = 0; i < n; ++i)
      fixed[i] = static_cast<std::int32_t>(std::round(static_cast<double>(f[i]) * scale));
    basis.fields_.push_back(std::move(fixed));
  }
  return basis;
}

std::size_t basis_bound(std::uint32_t vertex_count, std::uint32_t field_count) {
  return kBasisHeaderBytes +
         (std::size_t{field_count} + 1) * detail::positions_section_bound(vertex_count);
}

Result<std::size_t> encode_basis(const Basis& basis, std::span<std::uint8_t> out) {
  if (out.size() < basis_bound(basis.vertex_count(), basis.field_count()))
    return invalid_argument("encode_basis: output smaller than basis_bound()");
  ByteWriter w(out);
  w.put_u8(kFormatVersion);
  w.put_u32(basis.vertex_count());
  w.put_u8(static_cast<std::uint8_t>(basis.field_count()));
  w.put_u8(static_cast<std::uint8_t>(basis.fraction_bits()));
  const detail::CCtxPtr cctx = detail::make_cctx();
  std::vector<std::uint8_t> scratch;
  bool ok = detail::write_positions(w, basis.anchor(), scratch, cctx.get());
  for (std::uint32_t k = 0; ok && k < basis.field_count(); ++k)
    ok = detail::write_positions(w, basis.field(k), scratch, cctx.get());
  if (!ok) throw std::logic_error("encode_basis: basis_bound() too small");
  return w.size();
}

Result<Basis> decode_basis(std::span<const std::uint8_t> data,
                           std::uint32_t expected_vertex_count) {
  ByteReader r(data);
  std::uint8_t version = 0, field_count = 0, bits = 0;
  std::uint32_t vertex_count = 0;
  if (!r.get_u8(version) || !r.get_u32(vertex_count) || !r.get_u8(field_count) || !r.get_u8(bits))
    return parse_error("basis: truncated header (" + std::to_string(data.size()) + " bytes)");
  if (version != kFormatVersion)
    return parse_error("basis: format version " + std::to_string(version) +
                       " is not the supported " + std::to_string(kFormatVersion));
  if (expected_vertex_count == 0 || expected_vertex_count > kMaxVertexCount)
    return invalid_argument("decode_basis: expected vertex count " +
                            std::to_string(expected_vertex_count) + " is outside the limits");
  if (vertex_count != expected_vertex_count)
    return parse_error("basis: vertex count " + std::to_string(vertex_count) +
                       " is not the stream's " + std::to_string(expected_vertex_count));
  if (field_count == 0 || field_count > kMaxBasisFields)
    return parse_error("basis: field count " + std::to_string(field_count) + " is outside 1.." +
                       std::to_string(kMaxBasisFields));
  if (bits > detail::kMaxFractionBits)
    return parse_error("basis: " + std::to_string(bits) + " fraction bits exceed " +
                       std::to_string(detail::kMaxFractionBits));
  // Each section must at least hold its header: a cheap check before allocating.
  if (r.remaining() < (std::size_t{field_count} + 1) * 5) return parse_error("basis: truncated");
  const std::size_t decoded_bytes =
      (std::size_t{field_count} + 1) * std::size_t{vertex_count} * 3 * sizeof(std::int32_t);
  if (decoded_bytes > kMaxBasisExpansion * data.size())
    return parse_error("basis: " + std::to_string(data.size()) + " bytes claim " +
                       std::to_string(field_count + 1) + " shapes of " +
                       std::to_string(vertex_count) + " vertices, more than " +
                       std::to_string(kMaxBasisExpansion) + " times their size decoded");

  Basis basis;
  basis.vertex_count_ = vertex_count;
  basis.fraction_bits_ = bits;
  const std::size_t n = std::size_t{vertex_count} * 3;
  const detail::DCtxPtr dctx = detail::make_dctx();
  std::vector<std::uint8_t> scratch;
  basis.anchor_.resize(n);
  if (Status s = detail::read_positions(r, basis.anchor_, scratch, dctx.get(), "basis anchor"); !s)
    return s.error();
  for (std::uint32_t k = 0; k < field_count; ++k) {
    HugePageVector<std::int32_t> field(n);
    if (Status s = detail::read_positions(r, field, scratch, dctx.get(), "basis field"); !s)
      return s.error();
    for (std::int32_t v : field)
      if (v > kMaxFieldValue || v < -kMaxFieldValue)
        return parse_error("basis: field " + std::to_string(k) + " holds " + std::to_string(v) +
                           ", beyond the limit of " + std::to_string(kMaxFieldValue));
    basis.fields_.push_back(std::move(field));
  }
  if (r.remaining() != 0)
    return parse_error("basis: " + std::to_string(r.remaining()) + " trailing bytes");
  return basis;
}

}  // namespace lungstream::codec
