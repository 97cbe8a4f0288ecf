// Named landmarks of a pair of lungs, for registration demos and tests: the
// extreme vertices of each lung in LPS (+x left, +y posterior, +z superior).
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

namespace lungstream::mesh {

struct Landmark {
  std::string name;
  std::array<double, 3> position_mm{0, 0, 0};
};

// For each side of the midline x = 0 that has vertices, in this order:
// apex (most superior), base (most inferior), lateral (farthest from the
// midline), anterior (smallest y), posterior (largest y), named
// "apex_left", "base_left", ..., "posterior_right": ten for the built-in
// lung, spread over its whole extent. Each is a vertex, so it lies on the
// surface. No allocation beyond the result; empty for no vertices.
std::vector<Landmark> lung_landmarks(std::span<const float> positions_mm);

}  // namespace lungstream::mesh
