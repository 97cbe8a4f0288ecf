// STL: a binary file's facet count against its size and the maxima (assimp
// reads a triangle soup: three vertices per facet before welding); an ASCII
// file's facets and vertices counted before assimp stores them.
#include <cstring>
#include <fstream>

#include "format_limits.h"
#include "text_statements.h"

namespace lungstream::mesh {
namespace fs = std::filesystem;

namespace {

Status check_soup(const fs::path& path, std::uintmax_t facets, std::uintmax_t vertices,
                  const LoadOptions& options) {
  if (auto status = within_limit(path, "the STL holds", facets, "triangles", options.max_triangles);
      !status)
    return status;
  return within_limit(path, "the STL holds", vertices, "vertices before welding",
                      options.max_vertices);
}

}  // namespace

Status check_binary_stl_limits(const fs::path& path, std::uintmax_t size,
                               const LoadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  if (std::size_t(in.gcount()) < sizeof head)
    return parse_error(path.string() + ": truncated binary STL: " + std::to_string(size) +
                       " bytes, shorter than the 84-byte header");
  std::uint32_t facets = 0;
  std::memcpy(&facets, head + 80, 4);
  const std::uintmax_t expected = 84 + 50 * std::uintmax_t(facets);
  if (size < expected)
    return parse_error(path.string() + ": truncated binary STL: the header announces " +
                       std::to_string(facets) + " triangles (" + std::to_string(expected) +
                       " bytes), the file has " + std::to_string(size));
  return check_soup(path, facets, 3 * std::uintmax_t(facets), options);
}

Status check_ascii_stl_limits(const fs::path& path, const LoadOptions& options) {
  std::uintmax_t facets = 0, vertices = 0;
  const bool read = for_each_statement(path, [&](std::string_view word, std::size_t) {
    if (word == "facet") ++facets;
    if (word == "vertex") ++vertices;
  });
  if (!read) return io_error(path.string() + ": cannot be read");
  return check_soup(path, facets, vertices, options);
}

}  // namespace lungstream::mesh
