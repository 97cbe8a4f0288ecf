#include "point_cloud.h"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace lungstream::register_cli {
namespace {

constexpr std::uint64_t kMaxFileBytes = std::uint64_t{1} << 31;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool parse_number(std::string_view text, double& out) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(out);
}

Result<std::vector<double>> read_csv(const std::string& text, const std::string& path) {
  std::vector<double> points;
  std::istringstream lines(text);
  std::size_t number = 0;
  bool header = false;
  for (std::string raw; std::getline(lines, raw);) {
    ++number;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    if (!header) {
      if (line != "x_mm,y_mm,z_mm") return parse_error(fmt::format("{}:{}: the header must be x_mm,y_mm,z_mm", path, number));
      header = true;
      continue;
    }
    if (points.size() / 3 >= kMaxCloudPoints)
      return parse_error(fmt::format("{}:{}: more than {} points", path, number, kMaxCloudPoints));
    std::size_t start = 0;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const std::size_t comma = line.find(',', start);
      if ((axis < 2) == (comma == std::string_view::npos))
        return parse_error(fmt::format("{}:{}: expected three numbers x_mm,y_mm,z_mm", path, number));
      double value = 0.0;
      if (!parse_number(line.substr(start, comma - start), value))
        return parse_error(fmt::format("{}:{}: not a finite number", path, number));
      points.push_back(value);
      start = comma + 1;
    }
  }
  if (!header) return parse_error(path + ": no header x_mm,y_mm,z_mm");
  return points;
}

// PLY scalar types by name and size in bytes.
std::size_t ply_type_size(std::string_view type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32" || type == "float" ||
      type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

struct PlyProperty {
  std::string name, type;
  std::size_t offset = 0;
};

Result<std::vector<double>> read_ply(const std::string& text, const std::string& path) {
  auto bad = [&](const std::string& what) { return parse_error(path + ": PLY: " + what); };
  std::size_t at = 0;
  bool binary = false, in_vertex = false, vertex_seen = false, other_element_first = false;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t stride = 0;
  for (bool first = true;; first = false) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) return bad("the header has no end_header");
    const std::string_view line = trim(std::string_view(text).substr(at, end - at));
    at = end + 1;
    std::istringstream words{std::string(line)};
    std::string keyword;
    words >> keyword;
    if (first) {
      if (keyword != "ply") return bad("not a PLY file");
      continue;
    }
    if (keyword == "end_header") break;
    if (keyword == "format") {
      std::string format;
      words >> format;
      if (format == "binary_little_endian") binary = true;
      else if (format != "ascii") return bad("format " + format + " (ascii and binary_little_endian are read)");
    } else if (keyword == "element") {
      std::string name;
      words >> name;
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (!(words >> count) || count > kMaxCloudPoints)
          return bad(fmt::format("the vertex count must be a number up to {}", kMaxCloudPoints));
        vertex_seen = true;
      } else if (!vertex_seen) {
        other_element_first = true;
      }
    } else if (keyword == "property" && in_vertex) {
      PlyProperty p;
      words >> p.type >> p.name;
      if (p.type == "list") return bad("a list property in the vertex element");
      const std::size_t size = ply_type_size(p.type);
      if (size == 0) return bad("unknown property type " + p.type);
      p.offset = stride;
      stride += size;
      properties.push_back(p);
    }
  }
  if (!vertex_seen) return bad("no vertex element");
  if (other_element_first) return bad("the vertex element must come first");
  std::array<std::size_t, 3> xyz{};
  const char* axes[] = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    std::size_t found = properties.size();
    for (std::size_t i = 0; i < properties.size(); ++i)
      if (properties[i].name == axes[a]) found = i;
    if (found == properties.size()) return bad(fmt::format("the vertex element has no {}", axes[a]));
    if (properties[found].type != "float" && properties[found].type != "float32" &&
        properties[found].type != "double" && properties[found].type != "float64")
      return bad(fmt::format("{} must be float or double", axes[a]));
    xyz[a] = found;
  }
  std::vector<double> points;
  points.reserve(static_cast<std::size_t>(count) * 3);
  if (binary) {
    if ((text.size() - at) / stride < count)
      return bad(fmt::format("{} vertices claimed, the file holds {}", count, (text.size() - at) / stride));
    for (std::uint64_t v = 0; v < count; ++v)
      for (const std::size_t a : xyz) {
        const char* p = text.data() + at + static_cast<std::size_t>(v) * stride + properties[a].offset;
        double value = 0.0;
        if (ply_type_size(properties[a].type) == 4) {
          float f = 0.0f;
          std::memcpy(&f, p, sizeof f);
          value = static_cast<double>(f);
        } else {
          std::memcpy(&value, p, sizeof value);
        }
        if (!std::isfinite(value)) return bad(fmt::format("vertex {} has a non-finite coordinate", v));
        points.push_back(value);
      }
    return points;
  }
  std::istringstream rows(text.substr(at));
  for (std::uint64_t v = 0; v < count; ++v) {
    std::string row;
    if (!std::getline(rows, row)) return bad(fmt::format("{} vertices claimed, {} given", count, v));
    std::istringstream fields(row);
    std::vector<std::string> values(properties.size());
    for (std::string& value : values)
      if (!(fields >> value)) return bad(fmt::format("vertex {} has too few values", v));
    for (const std::size_t a : xyz) {
      double value = 0.0;
      if (!parse_number(values[a], value)) return bad(fmt::format("vertex {}: not a finite number", v));
      points.push_back(value);
    }
  }
  return points;
}

}  // namespace

Result<std::vector<double>> read_point_cloud(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return io_error(path + ": cannot read: not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return io_error(path + ": cannot read");
  if (size > kMaxFileBytes) return parse_error(fmt::format("{}: {} bytes, larger than a cloud may be", path, size));
  std::ifstream in(path, std::ios::binary);
  if (!in) return io_error(path + ": cannot read");
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), static_cast<std::streamsize>(size))) return io_error(path + ": cannot read");
  if (text.rfind("ply", 0) == 0) return read_ply(text, path);
  return read_csv(text, path);
}

}  // namespace lungstream::register_cli
