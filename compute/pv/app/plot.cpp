#include "plot.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace lungstream::pv::cli {
namespace {

#ifdef LUNGSTREAM_GNUPLOT
constexpr const char* kGnuplot = LUNGSTREAM_GNUPLOT;
#else
constexpr const char* kGnuplot = "gnuplot";
#endif

// gnuplot strings are single-quoted; a quote inside is doubled.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string script_for(const Plot& plot, const std::string& png_path) {
  std::ostringstream s;
  s.precision(10);
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    s << "$series" << i << " << EOD\n";
    const Series& series = plot.series[i];
    for (std::size_t k = 0; k < series.x.size(); ++k) {
      if (std::isnan(series.y[k])) {
        s << "\n";  // a blank line breaks the line in gnuplot
        continue;
      }
      s << series.x[k] << ' ' << series.y[k] << '\n';
    }
    s << "EOD\n";
  }
  s << "set terminal pngcairo size " << plot.width << ',' << plot.height
    << " enhanced font 'DejaVu Sans,11'\n"
    << "set output " << quoted(png_path) << "\n"
    << "set title " << quoted(plot.title) << "\n"
    << "set xlabel " << quoted(plot.x_label) << "\n"
    << "set ylabel " << quoted(plot.y_label) << "\n"
    << "set grid\nset key outside right top\n"
    << "plot ";
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    s << (i ? ", " : "") << "$series" << i << " using 1:2 with " << plot.series[i].style
      << " lw 2 title " << quoted(plot.series[i].title);
  }
  s << "\nset output\n";
  return s.str();
}

}  // namespace

Status render_png(const Plot& plot, const std::string& png_path) {
  const auto parent = std::filesystem::path(png_path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    return io_error(png_path + ": folder " + parent.string() + " does not exist");
  const std::string command = std::string(kGnuplot) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "w");
  if (pipe == nullptr) return io_error(png_path + ": cannot start gnuplot");
  const std::string script = script_for(plot, png_path);
  const bool written = std::fwrite(script.data(), 1, script.size(), pipe) == script.size();
  const int status = pclose(pipe);
  if (!written || status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
      return io_error(png_path + ": gnuplot is not installed (run deploy/install-deps.sh)");
    return io_error(png_path + ": gnuplot failed to draw the plot");
  }
  if (!std::filesystem::exists(png_path, ec)) return io_error(png_path + ": gnuplot wrote nothing");
  return Ok{};
}

}  // namespace lungstream::pv::cli
