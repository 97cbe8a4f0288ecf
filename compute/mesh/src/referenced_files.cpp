// Resolving the files a mesh refers to, and keeping them inside its folder.
#include "referenced_files.h"

#include <cctype>
#include <system_error>

namespace lungstream::mesh {
namespace fs = std::filesystem;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// glTF uris are RFC 3986 references: "%2E%2E" is "..". Decoding before
// judging refuses such a path whether or not the importer decodes it too.
std::string percent_decoded(std::string_view uri) {
  std::string out;
  out.reserve(uri.size());
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex_value(uri[i + 1]) >= 0 &&
        hex_value(uri[i + 2]) >= 0) {
      out += char(hex_value(uri[i + 1]) * 16 + hex_value(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// "scheme:" as RFC 3986 spells it: a letter, then letters, digits, + - or .
bool has_scheme(std::string_view uri) {
  const std::size_t colon = uri.find(':');
  if (colon == std::string_view::npos || colon == 0) return false;
  if (!std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (std::size_t i = 1; i < colon; ++i) {
    const auto c = static_cast<unsigned char>(uri[i]);
    if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return false;
  }
  return true;
}

}  // namespace

Result<fs::path> mesh_folder(const fs::path& mesh) {
  std::error_code ec;
  const fs::path parent = mesh.has_parent_path() ? mesh.parent_path() : fs::current_path(ec);
  fs::path folder = ec ? fs::path{} : fs::canonical(parent, ec);
  if (ec) return io_error(mesh.string() + ": cannot resolve its folder: " + ec.message());
  return folder;
}

bool lies_inside(const fs::path& folder, const fs::path& path) {
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(path, ec);
  if (ec) return false;
  const fs::path relative = resolved.lexically_relative(folder);
  return !relative.empty() && *relative.begin() != ".." && relative != ".";
}

Result<fs::path> resolve_uri(const fs::path& folder, std::string_view uri, bool allow_outside) {
  const std::string quoted = "uri '" + std::string(uri) + "'";
  if (has_scheme(uri))
    return parse_error(quoted + " is not a file in the mesh's folder (a scheme)");
  const fs::path relative(percent_decoded(uri));
  if (relative.empty()) return parse_error(quoted + " is empty");
  if (relative.is_absolute() && !allow_outside)
    return parse_error(quoted +
                       " is an absolute path; only files inside the mesh's folder are read");
  const fs::path target = folder / relative;
  if (!allow_outside && !lies_inside(folder, target))
    return parse_error(quoted + " leads outside the mesh's folder " + folder.string());
  return target;
}

}  // namespace lungstream::mesh
