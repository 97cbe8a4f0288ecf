#include "fiducial_markers.h"

#include <cmath>

namespace lungstream::viewer {

MarkerGeometry fiducial_markers(std::span<const Point> centres_mm, double radius_mm, std::uint32_t first_vertex) {
  MarkerGeometry g;
  // One face per octant: its corners on the +-x, +-y, +-z axes, ordered so
  // the face turns counter-clockwise seen from outside.
  for (const Point& c : centres_mm)
    for (int octant = 0; octant < 8; ++octant) {
      const std::array<double, 3> s{octant & 1 ? -1.0 : 1.0, octant & 2 ? -1.0 : 1.0, octant & 4 ? -1.0 : 1.0};
      std::array<std::array<double, 3>, 3> corners{{{s[0], 0, 0}, {0, s[1], 0}, {0, 0, s[2]}}};
      if (s[0] * s[1] * s[2] < 0) std::swap(corners[1], corners[2]);
      const double n = 1 / std::sqrt(3.0);
      for (const auto& corner : corners) {
        g.indices.push_back(first_vertex + std::uint32_t(g.positions.size() / 3));
        for (std::size_t i = 0; i < 3; ++i) {
          g.positions.push_back(float(c[i] + radius_mm * corner[i]));
          g.normals.push_back(float(s[i] * n));
        }
      }
    }
  return g;
}

}  // namespace lungstream::viewer
