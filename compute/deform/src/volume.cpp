// The volume polynomial and solving it for s (deform.h).
#include <cmath>
#include <limits>
#include <string>

#include "lungstream/deform/deform.h"

namespace lungstream::deform {
namespace {

struct V3 {
  double x, y, z;
};
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

}  // namespace

VolumePolynomial volume_polynomial(std::span<const float> base, std::span<const float> field,
                                   std::span<const std::uint32_t> indices) {
  // Centre on the bounds: the coefficients of a closed surface do not depend
  // on the origin, and small coordinates keep the double sums exact enough.
  const mesh::Bounds b = mesh::bounds(base);
  const V3 o{(b.min[0] + b.max[0]) / 2, (b.min[1] + b.max[1]) / 2, (b.min[2] + b.max[2]) / 2};
  auto point = [&](std::uint32_t v) {
    return V3{double(base[3 * v]) - o.x, double(base[3 * v + 1]) - o.y, double(base[3 * v + 2]) - o.z};
  };
  auto step = [&](std::uint32_t v) {
    return V3{double(field[3 * v]), double(field[3 * v + 1]), double(field[3 * v + 2])};
  };
  double c0 = 0, c1 = 0, c2 = 0, c3 = 0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    // a.(b x c) with every point p + s dp, expanded by powers of s.
    const V3 p = point(indices[t]), q = point(indices[t + 1]), r = point(indices[t + 2]);
    const V3 dp = step(indices[t]), dq = step(indices[t + 1]), dr = step(indices[t + 2]);
    const V3 qr = cross(q, r), dqr = cross(dq, r), qdr = cross(q, dr), dqdr = cross(dq, dr);
    c0 += dot(p, qr);
    c1 += dot(dp, qr) + dot(p, dqr) + dot(p, qdr);
    c2 += dot(dp, dqr) + dot(dp, qdr) + dot(p, dqdr);
    c3 += dot(dp, dqdr);
  }
  return {{c0 / 6, c1 / 6, c2 / 6, c3 / 6}};
}

std::array<float, 3> DeformationModel::displacement(std::size_t v) const {
  return {float(field[3 * v]) * field_scale, float(field[3 * v + 1]) * field_scale,
          float(field[3 * v + 2]) * field_scale};
}

Result<double> DeformationModel::scalar_for_volume(double volume_ml) const {
  if (!std::isfinite(volume_ml) || volume_ml <= 0)
    return invalid_argument("target volume must be finite and positive, got " + std::to_string(volume_ml));
  if (volume_ml < rest_volume_ml / 4 || volume_ml > rest_volume_ml * 4)
    return invalid_argument("target volume " + std::to_string(volume_ml) + " ml is outside 1/4 to 4 times the rest volume " +
                            std::to_string(rest_volume_ml) + " ml");
  const double target = volume_ml * 1000.0;
  const double rest = volume(0.0);
  if (target == rest) return 0.0;
  // Walk away from s = 0 in the direction that moves the volume toward the
  // target, as far as the volume keeps changing monotonically.
  const double dir = target > rest ? 1.0 : -1.0;
  auto g = [&](double sigma) { return dir * (volume(dir * sigma) - target); };  // < 0 before the root
  auto dg = [&](double sigma) { return volume.derivative(dir * sigma); };
  // First sigma > 0 where V' = 0: roots of 3 c3 s^2 + 2 c2 s + c1 at s = dir sigma.
  double limit = std::numeric_limits<double>::infinity();
  const double a = 3 * volume.c[3], bq = 2 * volume.c[2] * dir, cq = volume.c[1];
  if (std::abs(a) > 0) {
    const double disc = bq * bq - 4 * a * cq;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      for (double root : {(-bq - sq) / (2 * a), (-bq + sq) / (2 * a)})
        if (root > 0) limit = std::min(limit, root);
    }
  } else if (bq != 0 && -cq / bq > 0) {
    limit = -cq / bq;
  }
  double hi;
  if (std::isfinite(limit)) {
    hi = limit;
    if (g(hi) < 0)
      return invalid_argument("target volume " + std::to_string(volume_ml) +
                              " ml is beyond this field's reach (" +
                              std::to_string(volume(dir * hi) / 1000.0) + " ml at most)");
  } else {
    hi = std::abs(target - rest) / volume.c[1] + 1.0;
    for (int k = 0; g(hi) < 0; ++k) {
      if (k > 200) return invalid_argument("target volume " + std::to_string(volume_ml) + " ml is unreachable");
      hi *= 2;
    }
  }
  // Newton, kept inside the bracket [lo, hi] by bisection.
  double lo = 0.0, sigma = std::min(hi, std::abs(target - rest) / volume.c[1]);
  for (int k = 0; k < 200; ++k) {
    const double value = g(sigma);
    if (value < 0) lo = sigma;
    else hi = sigma;
    if (std::abs(value) <= 1e-12 * target || hi - lo <= 1e-15 * std::max(1.0, hi)) break;
    const double slope = dg(sigma);
    double next = slope > 0 ? sigma - value / slope : (lo + hi) / 2;
    if (!(next > lo && next < hi)) next = (lo + hi) / 2;
    sigma = next;
  }
  return dir * sigma;
}

Result<double> DeformationModel::scalar_for_breath(double pv_volume_ml, double frc_ml) const {
  if (!std::isfinite(frc_ml) || frc_ml <= 0)
    return invalid_argument("FRC must be finite and positive, got " + std::to_string(frc_ml));
  return scalar_for_volume(rest_volume_ml * pv_volume_ml / frc_ml);
}

}  // namespace lungstream::deform
