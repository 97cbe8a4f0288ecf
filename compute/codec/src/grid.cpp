// The quantization grid: validation, quantize and dequantize.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "lungstream/codec/codec.h"

namespace lungstream::codec {

Status validate(const Grid& grid) {
  for (double o : grid.origin_mm)
    if (!std::isfinite(o)) return invalid_argument("quantization grid: origin is not finite");
  if (!(grid.step_mm >= 1e-6 && grid.step_mm <= 1e3))
    return invalid_argument("quantization grid: step " + std::to_string(grid.step_mm) +
                            " mm is outside [1e-6, 1000] mm");
  return Ok{};
}

Result<Grid> grid_around(std::span<const float> xyz_mm, double step_mm) {
  Grid grid;
  grid.step_mm = step_mm;
  if (Status s = validate(grid); !s) return s.error();
  if (xyz_mm.size() % 3 != 0) return invalid_argument("grid_around: size is not a multiple of 3");
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < xyz_mm.size(); ++i) {
    const double v = static_cast<double>(xyz_mm[i]);
    if (!std::isfinite(v)) return invalid_argument("grid_around: a coordinate is not finite");
    lo[i % 3] = std::min(lo[i % 3], v);
    hi[i % 3] = std::max(hi[i % 3], v);
  }
  for (std::size_t a = 0; a < 3; ++a)
    grid.origin_mm[a] =
        xyz_mm.empty() ? 0.0 : std::round(0.5 * (lo[a] + hi[a]) / step_mm) * step_mm;
  return grid;
}

namespace {

constexpr double kInt32Low = static_cast<double>(std::numeric_limits<std::int32_t>::min());
constexpr double kInt32High = static_cast<double>(std::numeric_limits<std::int32_t>::max());

// The definition: round((p - origin) / step), ties away from zero, in double.
Status quantize_exact(const Grid& grid, std::span<const float> xyz_mm, std::span<std::int32_t> out,
                      std::size_t first, std::size_t last) {
  for (std::size_t i = first; i < last; ++i) {
    const double g =
        std::round((static_cast<double>(xyz_mm[i]) - grid.origin_mm[i % 3]) / grid.step_mm);
    if (!(g >= kInt32Low && g <= kInt32High))
      return invalid_argument("quantize: coordinate " + std::to_string(i) +
                              " is not finite or outside the int32 grid");
    out[i] = static_cast<std::int32_t>(g);
  }
  return Ok{};
}

// Values per block: a multiple of 3 (whole vertices) and of the vector width.
constexpr std::size_t kBlock = 768;

// The fast path over one block: a product with 1/step instead of the
// division, truncation of t +- 1/2 instead of round(). Both equal the
// definition unless t lies within 1e-6 of a half step (the product differs
// from the quotient by far less for |t| < 2^26) or is huge or not finite;
// such a block returns true and is redone exactly. Branch-free, so it
// vectorizes (this file is built with -fno-trapping-math for that); cloned
// for AVX2, picked at load time.
__attribute__((target_clones("avx2", "default"))) bool quantize_block_fast(
    const double* origin12, double inverse_step, const float* in, std::int32_t* out) {
  std::int32_t redo = 0;
  for (std::size_t i = 0; i < kBlock; i += 12) {
    for (std::size_t k = 0; k < 12; ++k) {
      const double t = (static_cast<double>(in[i + k]) - origin12[k]) * inverse_step;
      const bool usable = std::fabs(t) < 67108864.0;  // 2^26; false for NaN
      const double safe = usable ? t : 0.0;
      const double fraction = std::fabs(safe - static_cast<double>(static_cast<std::int32_t>(safe)));
      redo |= static_cast<std::int32_t>(!usable) |
              static_cast<std::int32_t>(std::fabs(fraction - 0.5) < 1e-6);
      out[i + k] = static_cast<std::int32_t>(safe + std::copysign(0.5, safe));
    }
  }
  return redo != 0;
}

}  // namespace

Status quantize(const Grid& grid, std::span<const float> xyz_mm, std::span<std::int32_t> out) {
  if (Status s = validate(grid); !s) return s;
  if (xyz_mm.size() != out.size() || xyz_mm.size() % 3 != 0)
    return invalid_argument("quantize: " + std::to_string(xyz_mm.size()) + " coordinates for " +
                            std::to_string(out.size()) + " outputs (need equal, multiple of 3)");
  double origin12[12];
  for (std::size_t k = 0; k < 12; ++k) origin12[k] = grid.origin_mm[k % 3];
  const double inverse_step = 1.0 / grid.step_mm;
  const std::size_t whole = xyz_mm.size() / kBlock * kBlock;
  for (std::size_t i = 0; i < whole; i += kBlock)
    if (quantize_block_fast(origin12, inverse_step, &xyz_mm[i], &out[i]))
      if (Status s = quantize_exact(grid, xyz_mm, out, i, i + kBlock); !s) return s;
  return quantize_exact(grid, xyz_mm, out, whole, xyz_mm.size());
}

void dequantize(const Grid& grid, std::span<const std::int32_t> q, std::span<float> out_mm) {
  if (q.size() != out_mm.size() || q.size() % 3 != 0)
    throw std::invalid_argument("dequantize: sizes differ or are not a multiple of 3");
  for (std::size_t i = 0; i < q.size(); i += 3)
    for (std::size_t a = 0; a < 3; ++a)
      out_mm[i + a] =
          static_cast<float>(grid.origin_mm[a] + static_cast<double>(q[i + a]) * grid.step_mm);
}

}  // namespace lungstream::codec
