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

Status quantize(const Grid& grid, std::span<const float> xyz_mm, std::span<std::int32_t> out) {
  if (Status s = validate(grid); !s) return s;
  if (xyz_mm.size() != out.size() || xyz_mm.size() % 3 != 0)
    return invalid_argument("quantize: " + std::to_string(xyz_mm.size()) + " coordinates for " +
                            std::to_string(out.size()) + " outputs (need equal, multiple of 3)");
  constexpr double lo = static_cast<double>(std::numeric_limits<std::int32_t>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  const double step = grid.step_mm;
  for (std::size_t i = 0; i < xyz_mm.size(); i += 3) {
    for (std::size_t a = 0; a < 3; ++a) {
      // Division (not a reciprocal multiply) keeps the error within step/2.
      const double g = std::round((static_cast<double>(xyz_mm[i + a]) - grid.origin_mm[a]) / step);
      if (!(g >= lo && g <= hi))
        return invalid_argument("quantize: coordinate " + std::to_string(i + a) +
                                " is not finite or outside the int32 grid");
      out[i + a] = static_cast<std::int32_t>(g);
    }
  }
  return Ok{};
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
