// How the lung is coloured: solid, by breathing phase (inhalation and
// exhalation tinted), or by displacement from the rest shape through viridis,
// with a legend bar drawn into the image.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "lungstream/result.h"

namespace lungstream::viewer {

enum class ColourMode { solid = 0, phase = 1, displacement = 2 };
std::string_view colour_mode_name(ColourMode mode);
// "solid", "phase" or "displacement". Error (invalid_argument): anything else.
Result<ColourMode> parse_colour_mode(std::string_view text);
ColourMode next_colour_mode(ColourMode mode);

// Viridis at t in [0, 1] (clamped), RGB in [0, 1]: the same polynomial as
// shaders/mesh_fragment.frag.
std::array<double, 3> viridis(double t);

// The displacement legend: a vertical bar at the image's right edge, viridis
// from 0 mm (bottom) to the map's maximum (top), over the lower half, with a
// tick every quarter. Writes into RGBA8 pixels, rows top to bottom.
void draw_displacement_legend(std::span<std::uint8_t> rgba, int width, int height);

}  // namespace lungstream::viewer
