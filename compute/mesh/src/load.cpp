// Reading mesh files through assimp, and mesh source strings.
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <exception>
#include <fstream>
#include <memory>
#include <system_error>
#include <vector>

#include "content_format.h"
#include "format_limits.h"
#include "guarded_io_system.h"
#include "lungstream/mesh/mesh.h"
#include "referenced_files.h"

namespace lungstream::mesh {
namespace fs = std::filesystem;

namespace {

// assimp's messages can span lines; the project's errors are one line.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text.empty() ? "unknown format or malformed file" : text;
}

Status check_file(const fs::path& path, const LoadOptions& options, std::uintmax_t& size) {
  const std::string name = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return io_error(name + ": no such file");
  if (fs::is_directory(status)) return io_error(name + ": is a directory, not a mesh file");
  if (!fs::is_regular_file(status)) return io_error(name + ": not a regular file");
  size = fs::file_size(path, ec);
  if (ec) return io_error(name + ": cannot read its size: " + ec.message());
  if (size == 0) return parse_error(name + ": empty file");
  if (size > options.max_file_bytes)
    return parse_error(name + ": " + std::to_string(size) + " bytes, more than the limit of " +
                       std::to_string(options.max_file_bytes));
  if (!std::ifstream(path, std::ios::binary)) return io_error(name + ": cannot open for reading");
  return Ok{};
}

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

Result<ContentFormat> sniff_file(const fs::path& path, std::uintmax_t size) {
  std::string head(std::size_t(std::min<std::uintmax_t>(size, kSniffBytes)), '\0');
  std::ifstream in(path, std::ios::binary);
  in.read(head.data(), std::streamsize(head.size()));
  if (std::size_t(in.gcount()) != head.size()) return io_error(path.string() + ": cannot be read");
  const ContentFormat format = sniff_content(head, size, lower_extension(path));
  if (format == ContentFormat::unknown)
    return parse_error(path.string() + ": unknown content: not OBJ, STL, PLY, glTF or GLB");
  return format;
}

Status check_limits(ContentFormat format, const fs::path& path, std::uintmax_t size,
                    const LoadOptions& options) {
  switch (format) {
    case ContentFormat::obj: return check_obj_limits(path, options);
    case ContentFormat::stl_ascii: return check_ascii_stl_limits(path, options);
    case ContentFormat::stl_binary: return check_binary_stl_limits(path, size, options);
    case ContentFormat::ply: return check_ply_limits(path, size, options);
    case ContentFormat::gltf: return check_gltf_limits(path, size, options);
    case ContentFormat::glb: return check_glb_limits(path, size, options);
    case ContentFormat::unknown: break;
  }
  return parse_error(path.string() + ": unknown content");
}

}  // namespace

Result<LoadedMesh> load_file(const fs::path& path, const LoadOptions& options) {
  std::uintmax_t size = 0;
  if (auto status = check_file(path, options, size); !status) return status.error();
  auto format = sniff_file(path, size);
  if (!format) return format.error();
  if (auto status = check_limits(*format, path, size, options); !status) return status.error();
  auto folder = mesh_folder(path);
  if (!folder) return folder.error();
  const std::string name = path.string();
  std::vector<float> positions;
  std::vector<std::uint32_t> indices;
  std::size_t skipped = 0;
  std::vector<std::string> refused;
  try {
    Assimp::Importer importer;
    // assimp picks its importer by the name's extension: give it the one the
    // content calls for. The importer owns (and deletes) the IO system.
    const bool named_right = extension_names(lower_extension(path), *format);
    const std::string importer_name =
        named_right ? name : name + "." + std::string(importer_extension(*format));
    auto io = std::make_unique<GuardedIoSystem>(path, importer_name, *folder,
                                                options.allow_outside_references);
    const GuardedIoSystem& guard = *io;
    importer.SetIOHandler(io.release());
    // Validation first, so later steps never see an index out of range.
    // Node transforms are baked in; welding and degenerate removal are ours.
    const aiScene* scene = importer.ReadFile(
        importer_name, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_PreTransformVertices);
    refused = guard.refused();
    if (scene == nullptr) {
      const std::string why = one_line(importer.GetErrorString());
      if (!refused.empty())
        return parse_error(name + ": " + why + " (refused to open " + refused.front() +
                           ": outside the mesh's folder or not a regular file)");
      return parse_error(name + ": " + why);
    }
    std::size_t vertex_total = 0, face_total = 0;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      vertex_total += scene->mMeshes[m]->mNumVertices;
      face_total += scene->mMeshes[m]->mNumFaces;
    }
    if (vertex_total > options.max_vertices)
      return parse_error(name + ": " + std::to_string(vertex_total) +
                         " vertices, more than the limit of " + std::to_string(options.max_vertices));
    if (face_total > options.max_triangles)
      return parse_error(name + ": " + std::to_string(face_total) +
                         " faces, more than the limit of " + std::to_string(options.max_triangles));
    positions.reserve(3 * vertex_total);
    indices.reserve(3 * face_total);
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[m];
      const auto base = std::uint32_t(positions.size() / 3);
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        positions.push_back(mesh->mVertices[v].x);
        positions.push_back(mesh->mVertices[v].y);
        positions.push_back(mesh->mVertices[v].z);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) {
          ++skipped;
          continue;
        }
        for (unsigned k = 0; k < 3; ++k) {
          if (face.mIndices[k] >= mesh->mNumVertices)
            return parse_error(name + ": face " + std::to_string(f) + " refers to vertex " +
                               std::to_string(face.mIndices[k]) + " but there are only " +
                               std::to_string(mesh->mNumVertices) + " vertices");
          indices.push_back(base + face.mIndices[k]);
        }
      }
    }
  } catch (const std::exception& e) {
    return parse_error(name + ": " + one_line(e.what()));
  }
  auto loaded = clean_triangles(std::move(positions), std::move(indices), options, name);
  if (!loaded) return loaded;
  loaded->report.non_triangles_skipped = skipped;
  loaded->report.format = std::string(content_format_name(*format));
  loaded->report.format_differs_from_name = !extension_names(lower_extension(path), *format);
  loaded->report.references_refused = std::move(refused);
  return loaded;
}

Result<LoadedMesh> open_source(std::string_view source, const LoadOptions& options) {
  constexpr std::string_view kBuiltin = "builtin";
  if (source.substr(0, kBuiltin.size()) != kBuiltin ||
      (source.size() > kBuiltin.size() && source[kBuiltin.size()] != ':'))
    return load_file(fs::path(std::string(source)), options);

  std::size_t vertices = kBuiltinDefaultVertices;
  if (source.size() > kBuiltin.size()) {
    const std::string_view digits = source.substr(kBuiltin.size() + 1);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), vertices);
    if (digits.empty() || ec != std::errc{} || end != digits.data() + digits.size())
      return invalid_argument("mesh source '" + std::string(source) +
                              "': the vertex count after 'builtin:' must be a whole number");
  }
  if (options.units != Units::automatic && options.units != Units::mm)
    return invalid_argument("mesh source '" + std::string(source) +
                            "': the built-in lung is in mm, units " +
                            std::string(units_name(options.units)) + " do not apply");
  auto mesh = builtin_lung(vertices);
  if (!mesh) return invalid_argument("mesh source '" + std::string(source) + "': " + mesh.error().message);
  LoadedMesh loaded;
  loaded.source = std::string(source);
  loaded.report.units = Units::mm;
  loaded.report.format = "builtin";
  loaded.report.input_vertices = mesh->vertex_count();
  loaded.report.input_triangles = mesh->triangle_count();
  loaded.mesh = std::move(*mesh);
  loaded.report.topology = analyze(loaded.mesh);
  return loaded;
}

}  // namespace lungstream::mesh
