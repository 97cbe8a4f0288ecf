// read_breath_trace_csv: the CSV form of a measured breathing trace.
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <string_view>

#include "lungstream/pv/breath_trace.h"

namespace lungstream::pv {
namespace {

enum class Column { time, volume, flow_ml_s, flow_l_min, pressure };

constexpr std::size_t kMaxLineLength = 1024;  // a row of five numbers fits many times over
constexpr double kMlPerSecondPerLitrePerMinute = 1000.0 / 60.0;

std::string shortest(double value) {
  std::array<char, 32> text{};
  const auto [end, ec] = std::to_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc{} ? std::string(text.data(), end) : std::to_string(value);
}

// "FILE:LINE: ", built only for an error message.
struct Where {
  const std::string& file;
  std::size_t line;
  std::string operator()() const { return file + ":" + std::to_string(line) + ": "; }
};

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string_view> split_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  for (std::size_t start = 0;;) {
    const auto comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

Result<std::vector<Column>> parse_header(std::string_view line, const Where& where) {
  std::vector<Column> columns;
  int time = 0, signals = 0, pressure = 0;
  for (std::string_view name : split_cells(line)) {
    if (name == "time_s") {
      columns.push_back(Column::time), ++time;
    } else if (name == "volume_ml") {
      columns.push_back(Column::volume), ++signals;
    } else if (name == "flow_ml_s") {
      columns.push_back(Column::flow_ml_s), ++signals;
    } else if (name == "flow_l_min") {
      columns.push_back(Column::flow_l_min), ++signals;
    } else if (name == "pressure_cmh2o") {
      columns.push_back(Column::pressure), ++pressure;
    } else {
      return parse_error(where() + "unknown column '" + std::string(name) +
                         "' (accepted: time_s, volume_ml, flow_ml_s, flow_l_min, pressure_cmh2o)");
    }
  }
  if (time != 1) return parse_error(where() + "the header needs exactly one time_s column");
  if (signals != 1)
    return parse_error(where() +
                       "the header needs exactly one of volume_ml, flow_ml_s, flow_l_min");
  if (pressure > 1) return parse_error(where() + "pressure_cmh2o appears more than once");
  return columns;
}

Result<double> parse_number(std::string_view cell, double max_abs, std::string_view name,
                            const Where& where) {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (cell.empty() || ec != std::errc{} || end != cell.data() + cell.size() ||
      !std::isfinite(value))
    return parse_error(where() + std::string(name) + " '" + std::string(cell) +
                       "' is not a finite number");
  if (std::abs(value) > max_abs)
    return parse_error(where() + std::string(name) + " " + std::string(cell) + " is beyond +-" +
                       shortest(max_abs));
  return value;
}

Result<BreathSample> parse_row(std::string_view line, const std::vector<Column>& columns,
                               const BreathTraceLimits& limits, const Where& where) {
  const auto cells = split_cells(line);
  if (cells.size() != columns.size())
    return parse_error(where() + "expected " + std::to_string(columns.size()) + " cells, found " +
                       std::to_string(cells.size()));
  BreathSample sample;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    Result<double> value = [&]() -> Result<double> {
      switch (columns[i]) {
        case Column::time:
          return parse_number(cells[i], limits.max_abs_time_s, "time_s", where);
        case Column::volume:
          return parse_number(cells[i], limits.max_abs_volume_ml, "volume_ml", where);
        case Column::flow_ml_s:
          return parse_number(cells[i], limits.max_abs_flow_ml_s, "flow_ml_s", where);
        case Column::flow_l_min:
          return parse_number(cells[i], limits.max_abs_flow_ml_s / kMlPerSecondPerLitrePerMinute,
                              "flow_l_min", where);
        case Column::pressure:
          return parse_number(cells[i], limits.max_abs_pressure_cmh2o, "pressure_cmh2o", where);
      }
      return parse_error(where() + "unhandled column");
    }();
    if (!value) return value.error();
    switch (columns[i]) {
      case Column::time:
        sample.time_s = *value;
        break;
      case Column::volume:
        sample.volume_ml = *value;
        break;
      case Column::flow_ml_s:
        sample.flow_ml_s = *value;
        break;
      case Column::flow_l_min:
        sample.flow_ml_s = *value * kMlPerSecondPerLitrePerMinute;
        break;
      case Column::pressure:
        sample.pressure_cmh2o = *value;
        break;
    }
  }
  return sample;
}

using LineBuffer = std::array<char, kMaxLineLength + 1>;

// Reads one line into `buffer` and sets `line` to it; false at the end of the
// input or on a line longer than kMaxLineLength (then `too_long` is set).
bool read_line(std::istream& in, LineBuffer& buffer, std::string_view& line, bool& too_long) {
  in.getline(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  if (in.fail() && !in.eof() && in.gcount() == static_cast<std::streamsize>(buffer.size() - 1)) {
    too_long = true;
    return false;
  }
  if (in.gcount() == 0 && (in.eof() || in.fail())) return false;
  // The count includes the newline unless the input ended first; a NUL stays in
  // the line so that its cell is refused rather than cut short.
  auto length = static_cast<std::size_t>(in.gcount());
  if (!in.eof()) --length;
  line = std::string_view(buffer.data(), length);
  return true;
}

}  // namespace

Result<std::vector<BreathSample>> read_breath_trace_csv(const std::filesystem::path& path,
                                                        const BreathTraceLimits& limits) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return io_error(name + ": is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return io_error(name + ": cannot open for reading");

  std::vector<Column> columns;
  std::vector<BreathSample> samples;
  LineBuffer buffer{};
  std::string_view line;
  std::size_t line_number = 0;
  bool too_long = false;
  while (read_line(in, buffer, line, too_long)) {
    ++line_number;
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    const Where where{name, line_number};
    if (columns.empty()) {
      auto header = parse_header(text, where);
      if (!header) return header.error();
      columns = std::move(*header);
      continue;
    }
    if (samples.size() >= limits.max_rows)
      return parse_error(where() + "more than " + std::to_string(limits.max_rows) + " rows");
    auto sample = parse_row(text, columns, limits, where);
    if (!sample) return sample.error();
    if (!samples.empty()) {
      const double interval = sample->time_s - samples.back().time_s;
      if (interval < 0.0) return parse_error(where() + "time_s goes backwards");
      if (interval == 0.0) return parse_error(where() + "time_s repeats the previous row's");
      if (interval < limits.min_interval_s)
        return parse_error(where() + "time_s only " + shortest(interval) +
                           " s after the previous row (faster than 1000 Hz)");
    }
    samples.push_back(*sample);
  }
  if (too_long)
    return parse_error(name + ":" + std::to_string(line_number + 1) + ": line longer than " +
                       std::to_string(kMaxLineLength) + " characters");
  if (in.bad()) return io_error(name + ": read failed");
  if (columns.empty()) return parse_error(name + ": empty file, expected a header row");
  if (samples.empty()) return parse_error(name + ": no samples after the header");
  return samples;
}

}  // namespace lungstream::pv
