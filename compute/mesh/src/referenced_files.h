// Files a mesh refers to (glTF buffers and images, OBJ material libraries):
// where they lie, judged on canonical paths so that neither "..", an absolute
// path nor a symlink leads out of the mesh's own folder.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "lungstream/result.h"

namespace lungstream::mesh {

// The canonical folder of the mesh file `mesh` (the working directory for a
// bare file name). Error (Code::io): the folder cannot be resolved.
Result<std::filesystem::path> mesh_folder(const std::filesystem::path& mesh);

// Whether `path`, with every symlink in the part that exists resolved, lies
// inside `folder` (a canonical path).
bool lies_inside(const std::filesystem::path& folder, const std::filesystem::path& path);

// The file a glTF uri that is not a data: URI names, percent-decoded and
// resolved against `folder`. Errors (Code::parse, naming the uri): a scheme
// (http:, file:, ...), and unless `allow_outside`, an absolute path or a
// target outside `folder`.
Result<std::filesystem::path> resolve_uri(const std::filesystem::path& folder, std::string_view uri,
                                          bool allow_outside);

}  // namespace lungstream::mesh
