// Line plots rendered to PNG by gnuplot (the pngcairo terminal).
#pragma once

#include <string>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::pv::cli {

struct Series {
  std::string title;
  std::vector<double> x, y;     // NaN y values leave a gap
  std::string style = "lines";  // a gnuplot `with` clause, e.g. "lines dt 2"
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 1000, height = 650;
};

// Renders `plot` to `png_path`. Errors: gnuplot missing or failing, a
// path that cannot be written.
Status render_png(const Plot& plot, const std::string& png_path);

}  // namespace lungstream::pv::cli
