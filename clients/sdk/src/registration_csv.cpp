// Fiducial CSV files: a fixed header, one named point (and weight) per row.
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include "lungstream/sdk/registration.h"

namespace lungstream::sdk {
namespace {

constexpr std::size_t kMaxNameLength = 64;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

bool parse_number(std::string_view text, double& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(out);
}

bool printable(std::string_view name) {
  for (const char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  return true;
}

}  // namespace

Result<FiducialTable> parse_fiducials_csv(const std::string& text, const std::string& source) {
  auto refuse = [&](std::size_t line, const std::string& what) {
    return Error{ErrorCode::invalid_argument, fmt::format("{}:{}: {}", source, line, what)};
  };
  FiducialTable table;
  std::set<std::string, std::less<>> names;
  std::size_t columns = 0;  // 0 until the header is read
  std::size_t line_number = 0;
  std::istringstream lines(text);
  for (std::string raw; std::getline(lines, raw);) {
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = split(line);
    if (columns == 0) {
      const bool weighted = fields.size() == 5 && fields[4] == "weight";
      if ((fields.size() != 4 && !weighted) || fields[0] != "name" || fields[1] != "x_mm" ||
          fields[2] != "y_mm" || fields[3] != "z_mm")
        return refuse(line_number, "the header must be name,x_mm,y_mm,z_mm (optionally ,weight)");
      columns = fields.size();
      continue;
    }
    if (fields.size() != columns)
      return refuse(line_number, fmt::format("{} fields, the header has {}", fields.size(), columns));
    if (table.fiducials.size() == kMaxFiducials)
      return refuse(line_number, fmt::format("more than {} fiducials", kMaxFiducials));
    const std::string_view name = fields[0];
    if (name.empty() || name.size() > kMaxNameLength || !printable(name))
      return refuse(line_number, fmt::format("a fiducial name must be 1 to {} printable characters",
                                             kMaxNameLength));
    if (!names.emplace(name).second)
      return refuse(line_number, fmt::format("fiducial '{}' is given twice", name));
    Fiducial f{std::string(name), {}};
    for (std::size_t axis = 0; axis < 3; ++axis)
      if (!parse_number(fields[axis + 1], f.position_mm[axis]))
        return refuse(line_number, fmt::format("'{}' is not a finite number", fields[axis + 1]));
    if (columns == 5) {
      double weight = 0.0;
      if (!parse_number(fields[4], weight) || weight < 0.0)
        return refuse(line_number, fmt::format("weight '{}' is not a finite number >= 0", fields[4]));
      table.weights.push_back(weight);
    }
    table.fiducials.push_back(std::move(f));
  }
  if (columns == 0) return refuse(line_number, "no header name,x_mm,y_mm,z_mm");
  return table;
}

Result<FiducialTable> read_fiducials_csv(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || !std::filesystem::is_regular_file(path, ec))
    return Error{ErrorCode::io, fmt::format("{}: cannot read: not a regular file", path)};
  if (size > kMaxFiducialFileBytes)
    return Error{ErrorCode::invalid_argument,
                 fmt::format("{}: {} bytes, more than a fiducials file may hold ({})", path, size,
                             kMaxFiducialFileBytes)};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::io, fmt::format("{}: cannot read", path)};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_fiducials_csv(text.str(), path);
}

}  // namespace lungstream::sdk
