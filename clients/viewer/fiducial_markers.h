// The fiducials as small markers: a flat-shaded octahedron around each one,
// drawn with the lung (in the same buffers, so the registration and the
// camera move them with it) and coloured white by the fragment shader (the
// static buffer flags a marker's vertices, mesh_buffers.h).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mesh_buffers.h"

namespace lungstream::viewer {

struct MarkerGeometry {
  std::vector<float> positions;        // mm, 3 floats a vertex
  std::vector<float> normals;          // unit, 3 floats a vertex
  std::vector<std::uint32_t> indices;  // counter-clockwise from outside, numbered from first_vertex
};

// An octahedron of `radius_mm` (centre to tip) at each of `centres_mm`, its
// vertices numbered from `first_vertex` (the lung's vertex count).
MarkerGeometry fiducial_markers(std::span<const Point> centres_mm, double radius_mm, std::uint32_t first_vertex);

}  // namespace lungstream::viewer
