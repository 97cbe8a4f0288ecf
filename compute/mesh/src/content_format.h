// What a mesh file is, decided from its first bytes (magic numbers and
// headers), so that a name cannot send a file to the wrong parser.
#pragma once

#include <cstdint>
#include <string_view>

namespace lungstream::mesh {

enum class ContentFormat { unknown, obj, stl_ascii, stl_binary, ply, gltf, glb };

// "OBJ", "ASCII STL", "binary STL", "PLY", "glTF", "GLB" (or "unknown").
std::string_view content_format_name(ContentFormat format);
// The extension that makes assimp pick the importer for `format`: "obj", ...
std::string_view importer_extension(ContentFormat format);
// The format a lower-case extension without its dot names ("stl" names both STLs).
bool extension_names(std::string_view extension, ContentFormat format);

// `head` is the file's first bytes (up to kSniffBytes), `file_size` its size.
// Magic first (GLB "glTF", "ply"), then text (a JSON object is glTF, "solid"
// an ASCII STL, an OBJ statement OBJ), then a binary STL whose facet count
// matches the size exactly. A binary STL has no magic: when nothing else
// matches and the name ends in .stl, it is taken as one, so that its own check
// says what is wrong with it. Anything else is unknown.
constexpr std::size_t kSniffBytes = 65536;
ContentFormat sniff_content(std::string_view head, std::uintmax_t file_size,
                            std::string_view extension);

}  // namespace lungstream::mesh
