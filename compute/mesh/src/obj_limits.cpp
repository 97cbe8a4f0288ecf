// OBJ: assimp makes a vertex of every face corner (welding is ours, later), so
// the corners of faces, lines and points count against max_vertices, as do
// the positions themselves; a face of n corners makes n - 2 triangles.
#include <algorithm>

#include "format_limits.h"
#include "text_statements.h"

namespace lungstream::mesh {

Status check_obj_limits(const std::filesystem::path& path, const LoadOptions& options) {
  std::uintmax_t positions = 0, corners = 0, triangles = 0;
  const bool read = for_each_statement(path, [&](std::string_view word, std::size_t words) {
    if (word == "v") ++positions;
    if (word == "f" || word == "l" || word == "p") corners += words - 1;
    if (word == "f" && words > 3) triangles += words - 3;
  });
  if (!read) return io_error(path.string() + ": cannot be read");
  const std::uintmax_t vertices = std::max(positions, corners);
  if (auto status = within_limit(path, "the OBJ holds", vertices,
                                 "vertices (positions or face corners)", options.max_vertices);
      !status)
    return status;
  return within_limit(path, "the OBJ's faces make", triangles, "triangles", options.max_triangles);
}

}  // namespace lungstream::mesh
