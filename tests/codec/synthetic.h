// A small synthetic breathing surface for the codec tests: a UV sphere whose
// vertices move along a regional field (more at the base than at the apex),
// scaled by a breathing scalar, plus an optional second field. The codec only
// sees positions and indices, so the tests need nothing from compute/mesh.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

namespace lungstream::codec::test {

struct Surface {
  std::vector<float> rest;             // xyz per vertex, mm
  std::vector<float> field;            // mm per unit scalar
  std::vector<float> field2;           // a second, independent field
  std::vector<std::uint32_t> indices;  // triangle list
  std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(rest.size() / 3); }
};

inline Surface sphere(std::uint32_t rings, std::uint32_t segments, double radius_mm = 80.0) {
  Surface s;
  for (std::uint32_t r = 0; r <= rings; ++r) {
    const double theta = std::numbers::pi * r / rings;
    for (std::uint32_t k = 0; k < segments; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / segments;
      const double nx = std::sin(theta) * std::cos(phi), ny = std::sin(theta) * std::sin(phi),
                   nz = std::cos(theta);
      s.rest.insert(s.rest.end(), {static_cast<float>(radius_mm * nx + 12.5),
                                   static_cast<float>(radius_mm * ny - 40.25),
                                   static_cast<float>(radius_mm * nz * 1.3 + 7.0)});
      const double w = 0.4 + 0.6 * (1.0 - nz) / 2.0;  // the base moves more than the apex
      s.field.insert(s.field.end(),
                     {static_cast<float>(w * nx * 9.0), static_cast<float>(w * ny * 6.0),
                      static_cast<float>(w * nz * 14.0 - 3.0)});
      s.field2.insert(s.field2.end(),
                      {static_cast<float>(2.0 * ny * nz), 0.5f, static_cast<float>(1.5 * nx)});
    }
  }
  for (std::uint32_t r = 0; r < rings; ++r)
    for (std::uint32_t k = 0; k < segments; ++k) {
      const std::uint32_t a = r * segments + k, b = r * segments + (k + 1) % segments;
      const std::uint32_t c = a + segments, d = b + segments;
      s.indices.insert(s.indices.end(), {a, c, b, b, c, d});
    }
  return s;
}

// Breathing scalar at time t (s): a smooth asymmetric cycle of 4 s.
inline double breath(double t) {
  const double x = std::fmod(t, 4.0) / 4.0;
  return 0.5 -
         0.5 * std::cos(2.0 * std::numbers::pi * (x + 0.08 * std::sin(2.0 * std::numbers::pi * x)));
}

// Positions at time t: rest + s1 * field + s2 * field2 (+ a small motion no
// basis explains when off_basis > 0), computed in float like a deformer.
inline std::vector<float> frame_at(const Surface& s, double t, bool second_field = false,
                                   double off_basis_mm = 0.0) {
  const float s1 = static_cast<float>(breath(t));
  const float s2 = second_field ? static_cast<float>(0.3 * std::sin(1.7 * t)) : 0.0f;
  std::vector<float> p(s.rest.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    p[i] = s.rest[i] + s1 * s.field[i] + s2 * s.field2[i];
    if (off_basis_mm > 0.0)
      p[i] += static_cast<float>(off_basis_mm * std::sin(0.05 * static_cast<double>(i) + 3.0 * t));
  }
  return p;
}

// Equal triangle lists up to a rotation of each triangle's corners: the
// index codec keeps the triangle order and winding but may rotate the three
// corners of a triangle.
inline bool same_triangles(std::span<const std::uint32_t> a, std::span<const std::uint32_t> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t t = 0; t < a.size(); t += 3) {
    bool match = false;
    for (std::size_t r = 0; r < 3 && !match; ++r)
      match = a[t] == b[t + r] && a[t + 1] == b[t + (r + 1) % 3] && a[t + 2] == b[t + (r + 2) % 3];
    if (!match) return false;
  }
  return true;
}

}  // namespace lungstream::codec::test
