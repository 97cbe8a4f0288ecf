// PLY: the header names element counts that assimp allocates for before it
// reads a byte of data (and leaks when the data then runs out). Each element
// needs some minimum of bytes: refuse counts the file is too short to hold,
// and counts beyond the configured maxima.
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "format_limits.h"

namespace lungstream::mesh {
namespace fs = std::filesystem;

namespace {

std::uintmax_t scalar_bytes(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "double" || type == "float64") return 8;
  return 4;
}

struct Element {
  std::string name;
  std::uintmax_t count = 0;
  std::uintmax_t min_bytes = 0;  // of one element
};

Status check_against_options(const fs::path& path, const Element& element,
                             const LoadOptions& options) {
  const std::uintmax_t limit = element.name == "vertex" ? options.max_vertices
                               : element.name == "face" ? options.max_triangles
                                                        : ~std::uintmax_t{0};
  return within_limit(path, "the PLY header announces", element.count, element.name + " elements",
                      limit);
}

}  // namespace

Status check_ply_limits(const fs::path& path, std::uintmax_t size, const LoadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  std::string header(std::size_t(std::min<std::uintmax_t>(size, kMaxPlyHeaderBytes)), '\0');
  in.read(header.data(), std::streamsize(header.size()));
  header.resize(std::size_t(in.gcount()));
  const std::size_t end = header.find("end_header");
  const std::size_t data_start = end == std::string::npos ? end : header.find('\n', end);
  if (data_start == std::string::npos)
    return parse_error(path.string() + ": PLY header without end_header in its first " +
                       std::to_string(kMaxPlyHeaderBytes) + " bytes");
  std::istringstream lines(header.substr(0, end));
  std::string line, format;
  std::vector<Element> elements;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "format") {
      words >> format;
    } else if (word == "element") {
      Element element;
      if (!(words >> element.name >> element.count))
        return parse_error(path.string() + ": malformed PLY header line '" + line + "'");
      elements.push_back(element);
    } else if (word == "property" && !elements.empty()) {
      std::string type;
      words >> type;
      if (type == "list") words >> type;  // the count's type: an empty list still has it
      // ASCII: at least one digit and a separator per property.
      elements.back().min_bytes += format == "ascii" ? 2 : scalar_bytes(type);
    }
  }
  const std::uintmax_t available = size - (data_start + 1);
  std::uintmax_t needed = 0;
  for (const Element& element : elements) {
    if (auto status = check_against_options(path, element, options); !status) return status;
    const std::uintmax_t per = std::max<std::uintmax_t>(element.min_bytes, 1);
    if (element.count > available / per || needed + element.count * per > available)
      return parse_error(path.string() + ": the PLY header announces " +
                         std::to_string(element.count) + " " + element.name +
                         " elements, more than the " + std::to_string(available) +
                         " bytes after it can hold");
    needed += element.count * per;
  }
  return Ok{};
}

}  // namespace lungstream::mesh
