// Content sniffing for the mesh formats load_file reads.
#include "content_format.h"

#include <algorithm>
#include <array>
#include <cstring>

namespace lungstream::mesh {
namespace {

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

// Text files hold no NUL and no control bytes but whitespace (UTF-8 is fine).
bool is_text(std::string_view bytes) {
  return std::none_of(bytes.begin(), bytes.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 && u != '\t' && u != '\n' && u != '\r' && u != '\f' && u != '\v';
  });
}

std::string_view trim_left(std::string_view text) {
  const std::size_t start = text.find_first_not_of(" \t\r\n\f\v");
  return start == std::string_view::npos ? std::string_view{} : text.substr(start);
}

// The first line that is neither blank nor a comment starts with a statement
// of the OBJ format.
bool starts_like_obj(std::string_view text) {
  static constexpr std::array<std::string_view, 14> kStatements = {
      "v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "mtllib", "usemtl", "usemap", "maplib"};
  while (!text.empty()) {
    const std::size_t end = std::min(text.find('\n'), text.size());
    const std::string_view line = trim_left(text.substr(0, end));
    text.remove_prefix(std::min(end + 1, text.size()));
    if (line.empty() || line.front() == '#') continue;
    const std::string_view word = line.substr(0, line.find_first_of(" \t\r"));
    return std::find(kStatements.begin(), kStatements.end(), word) != kStatements.end();
  }
  return false;
}

bool is_exact_binary_stl(std::string_view head, std::uintmax_t file_size) {
  if (head.size() < 84) return false;
  std::uint32_t facets = 0;
  std::memcpy(&facets, head.data() + 80, 4);
  return file_size == 84 + 50 * std::uintmax_t(facets);
}

struct FormatNames {
  ContentFormat format;
  std::string_view name, extension;
};
constexpr std::array<FormatNames, 6> kNames = {{{ContentFormat::obj, "OBJ", "obj"},
                                                {ContentFormat::stl_ascii, "ASCII STL", "stl"},
                                                {ContentFormat::stl_binary, "binary STL", "stl"},
                                                {ContentFormat::ply, "PLY", "ply"},
                                                {ContentFormat::gltf, "glTF", "gltf"},
                                                {ContentFormat::glb, "GLB", "glb"}}};

const FormatNames* names_of(ContentFormat format) {
  for (const FormatNames& names : kNames)
    if (names.format == format) return &names;
  return nullptr;
}

}  // namespace

std::string_view content_format_name(ContentFormat format) {
  const FormatNames* names = names_of(format);
  return names ? names->name : "unknown";
}

std::string_view importer_extension(ContentFormat format) {
  const FormatNames* names = names_of(format);
  return names ? names->extension : "";
}

bool extension_names(std::string_view extension, ContentFormat format) {
  return format != ContentFormat::unknown && extension == importer_extension(format);
}

ContentFormat sniff_content(std::string_view head, std::uintmax_t file_size,
                            std::string_view extension) {
  if (starts_with(head, "glTF")) return ContentFormat::glb;
  if (starts_with(head, "ply\n") || starts_with(head, "ply\r")) return ContentFormat::ply;
  if (is_text(head)) {
    std::string_view text = head;
    if (starts_with(text, "\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
    const std::string_view start = trim_left(text);
    if (starts_with(start, "{")) return ContentFormat::gltf;
    if (starts_with(start, "solid")) return ContentFormat::stl_ascii;
    if (starts_like_obj(text)) return ContentFormat::obj;
  }
  if (is_exact_binary_stl(head, file_size)) return ContentFormat::stl_binary;
  if (extension == "stl") return ContentFormat::stl_binary;
  return ContentFormat::unknown;
}

}  // namespace lungstream::mesh
