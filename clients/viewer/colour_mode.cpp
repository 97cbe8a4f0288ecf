#include "colour_mode.h"

#include <algorithm>
#include <string>

namespace lungstream::viewer {

std::string_view colour_mode_name(ColourMode mode) {
  switch (mode) {
    case ColourMode::phase: return "phase";
    case ColourMode::displacement: return "displacement";
    case ColourMode::solid: break;
  }
  return "solid";
}

Result<ColourMode> parse_colour_mode(std::string_view text) {
  for (ColourMode m : {ColourMode::solid, ColourMode::phase, ColourMode::displacement})
    if (text == colour_mode_name(m)) return m;
  return invalid_argument("--colour: '" + std::string(text) + "' is not solid, phase or displacement");
}

ColourMode next_colour_mode(ColourMode mode) { return ColourMode((int(mode) + 1) % 3); }

std::array<double, 3> viridis(double t) {
  static constexpr double c[7][3] = {
      {0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
      {0.1050930431085774, 1.404613529898575, 1.384590162594685},
      {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
      {-4.634230498983486, -5.799100973351585, -19.33244095627987},
      {6.228269936347081, 14.17993336680509, 56.69055260068105},
      {4.776384997670288, -13.74514537774601, -65.35303263337234},
      {-5.435455855934631, 4.645852612178535, 26.3124352495832}};
  t = std::clamp(t, 0.0, 1.0);
  std::array<double, 3> rgb{};
  for (std::size_t i = 0; i < 3; ++i) {
    double v = c[6][i];
    for (int k = 5; k >= 0; --k) v = c[std::size_t(k)][i] + t * v;
    rgb[i] = std::clamp(v, 0.0, 1.0);
  }
  return rgb;
}

void draw_displacement_legend(std::span<std::uint8_t> rgba, int width, int height) {
  const int bar_width = std::max(4, width / 40), margin = std::max(2, width / 100);
  const int top = height / 2, bottom = height - 1 - margin;
  if (bottom <= top || bar_width + margin + 6 > width) return;
  for (int y = top; y <= bottom; ++y) {
    const double t = double(bottom - y) / (bottom - top);
    const std::array<double, 3> rgb = viridis(t);
    const int quarter = (bottom - top) / 4;
    const bool tick = quarter > 0 && (bottom - y) % quarter == 0;
    const int x0 = width - margin - bar_width - (tick ? 4 : 0);
    for (int x = x0; x < width - margin; ++x) {
      std::uint8_t* p = &rgba[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
      const bool in_bar = x >= width - margin - bar_width;
      for (std::size_t i = 0; i < 3; ++i) p[i] = in_bar ? std::uint8_t(rgb[i] * 255 + 0.5) : 255;
      p[3] = 255;
    }
  }
}

}  // namespace lungstream::viewer
