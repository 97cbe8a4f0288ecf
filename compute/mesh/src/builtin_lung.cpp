// The built-in procedural pair of lungs (mesh.h, builtin_lung).
//
// Each lung is a cube-sphere (six n x n grids on a cube, projected to the unit
// sphere with the tangent warp so the cells are near-uniform) mapped onto a
// lung shape: the polar angle picks a point on a meridian profile (rounded
// apex, costal wall, the sharp costophrenic rim, then the concave
// diaphragmatic dome), the azimuth a point on a D-shaped cross-section (round
// costal side, flat mediastinal side). Smooth bumps press the hilum (and on the
// left the cardiac notch) into the mediastinal face. Every step is injective,
// so the result is a closed 2-manifold sphere per lung.
#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "lungstream/mesh/mesh.h"

namespace lungstream::mesh {
namespace {

struct Bump {
  double z, y, depth, sigma;  // centre height above the rim and AP position (mm), depth, width
};

struct LungShape {
  int side;                  // +1 left lung (+x in LPS), -1 right
  double lateral, medial;    // half-widths of the widest cross-section, costal and mediastinal side
  double depth;              // antero-posterior half-depth
  double height;             // apex above the costophrenic rim
  double dome;               // rise of the diaphragmatic dome above the rim
  double rim_z;              // height of the rim (the right hemidiaphragm sits higher)
  double mediastinum;        // distance of the flat medial face from the midline
  double posterior_drop;     // rim lower posteriorly: mm of z per mm of y, fading to the apex
  Bump hilum;
  Bump notch;                // cardiac notch (depth 0 on the right)
};

// Shapes in mm before the volume is scaled to 2400 ml (proportions from adult
// chest CT: the right lung shorter and broader, the left with the cardiac notch).
constexpr LungShape kLeft{+1, 55, 38, 80, 185, 40, 0, 40, 0.25,
                          {0.45 * 185, 10, 14, 24}, {0.22 * 185, -45, 12, 32}};
constexpr LungShape kRight{-1, 60, 40, 85, 170, 45, 15, 40, 0.25,
                           {0.45 * 170, 10, 15, 24}, {0, 0, 0, 1}};

constexpr double kRimFraction = 0.70;  // share of the polar angle above the rim

double gauss(double dz, double dy, double sigma) {
  return std::exp(-(dz * dz + dy * dy) / (2 * sigma * sigma));
}

// Maps a unit direction to the lung surface, in LPS mm.
void place(const LungShape& s, double dx, double dy, double dz, float* out) {
  const double t = std::acos(std::clamp(dz, -1.0, 1.0)) / std::numbers::pi;  // 0 apex, 1 base
  double radius, z;
  if (t <= kRimFraction) {
    const double alpha = t / kRimFraction * std::numbers::pi / 2;
    radius = std::pow(std::sin(alpha), 1.2);
    z = s.height * std::cos(alpha);
  } else {
    const double u = (t - kRimFraction) / (1 - kRimFraction);
    radius = 1 - u;
    z = s.dome * (1 - radius * radius);
  }
  const double rho = std::hypot(dx, dy);
  const double cx = rho > 1e-12 ? dx / rho : 1.0, cy = rho > 1e-12 ? dy / rho : 0.0;
  double x = radius * (cx >= 0 ? s.lateral * cx : -s.medial * std::sqrt(-cx));
  const double y = radius * s.depth * cy;
  const double medial_weight = cx < 0 ? cx * cx : 0.0;
  x += medial_weight * s.hilum.depth * gauss(z - s.hilum.z, y - s.hilum.y, s.hilum.sigma);
  const double anterior = cy < 0 ? -cy : 0.0;
  x += medial_weight * anterior * s.notch.depth * gauss(z - s.notch.z, y - s.notch.y, s.notch.sigma);
  z -= s.posterior_drop * y * std::clamp(1 - z / s.height, 0.0, 1.0);
  out[0] = float(s.side * (s.mediastinum + s.medial + x));
  out[1] = float(y);
  out[2] = float(s.rim_z + z);
}

// Appends one lung with `n` cells along each cube edge: 6 n^2 + 2 vertices.
void append_lung(const LungShape& shape, int n, Mesh& mesh) {
  std::vector<float> lattice;
  std::vector<std::uint32_t> indices;
  const auto row = std::uint32_t(n + 1);
  for (int axis = 0; axis < 3; ++axis)
    for (int high = 0; high < 2; ++high) {
      const auto first = std::uint32_t(lattice.size() / 3);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          float p[3];
          p[axis] = float(high * n);
          p[u] = float(i);
          p[v] = float(j);
          lattice.insert(lattice.end(), p, p + 3);
        }
      for (std::uint32_t j = 0; j < std::uint32_t(n); ++j)
        for (std::uint32_t i = 0; i < std::uint32_t(n); ++i) {
          const std::uint32_t a = first + j * row + i, b = a + 1, c = a + row + 1, d = a + row;
          // Counter-clockwise seen from outside: (u, v) order on the high face.
          if (high) indices.insert(indices.end(), {a, b, c, a, c, d});
          else indices.insert(indices.end(), {a, c, b, a, d, c});
        }
    }
  // Grid points on cube edges and corners are repeated exactly (integers).
  std::vector<unsigned int> remap(lattice.size() / 3);
  const std::size_t unique = meshopt_generateVertexRemap(remap.data(), indices.data(), indices.size(),
                                                         lattice.data(), remap.size(), 3 * sizeof(float));
  std::vector<float> welded(3 * unique);
  meshopt_remapVertexBuffer(welded.data(), lattice.data(), remap.size(), 3 * sizeof(float), remap.data());
  meshopt_remapIndexBuffer(indices.data(), indices.data(), indices.size(), remap.data());

  const auto offset = std::uint32_t(mesh.vertex_count());
  const std::size_t start = mesh.positions.size();
  mesh.positions.resize(start + welded.size());
  for (std::size_t k = 0; k < unique; ++k) {
    double c[3];
    for (std::size_t a = 0; a < 3; ++a)
      c[a] = std::tan((2.0 * double(welded[3 * k + a]) / n - 1.0) * std::numbers::pi / 4);
    const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    place(shape, c[0] / len, c[1] / len, c[2] / len, &mesh.positions[start + 3 * k]);
  }
  // Mirroring the right lung reverses its winding: orient by volume.
  const std::span<const float> lung(mesh.positions.data() + start, welded.size());
  const bool reverse = signed_volume_mm3(lung, indices) < 0;
  for (std::size_t t = 0; t < indices.size(); t += 3) {
    if (reverse) std::swap(indices[t + 1], indices[t + 2]);
    for (std::size_t k = 0; k < 3; ++k) mesh.indices.push_back(offset + indices[t + k]);
  }
}

}  // namespace

Result<Mesh> builtin_lung(std::size_t vertices) {
  if (vertices < kBuiltinMinVertices || vertices > kBuiltinMaxVertices)
    return invalid_argument("the built-in lung takes " + std::to_string(kBuiltinMinVertices) + " to " +
                            std::to_string(kBuiltinMaxVertices) + " vertices, not " +
                            std::to_string(vertices));
  // Left n_l and right n_r (the right lung is larger, so n_r >= n_l), nearest
  // total 6 (n_l^2 + n_r^2) + 4 to the request.
  const auto target = double(vertices);
  const int guess = int(std::lround(std::sqrt((target - 4) / 12)));
  int best_l = guess, best_r = guess;
  double best_error = 1e300;
  for (int l = std::max(2, guess - 1); l <= guess + 1; ++l)
    for (int r = l; r <= l + 1; ++r) {
      const double error = std::abs(6.0 * (l * l + r * r) + 4 - target);
      if (error < best_error) {
        best_error = error;
        best_l = l;
        best_r = r;
      }
    }
  Mesh mesh;
  const std::size_t expected = 6 * std::size_t(best_l * best_l + best_r * best_r) + 4;
  mesh.positions.reserve(3 * expected);
  mesh.indices.reserve(3 * (expected - 4) * 2);
  append_lung(kLeft, best_l, mesh);
  append_lung(kRight, best_r, mesh);
  const double scale = std::cbrt(kBuiltinVolumeMl / volume_ml(mesh));
  for (float& x : mesh.positions) x = float(double(x) * scale);
  return mesh;
}

}  // namespace lungstream::mesh
