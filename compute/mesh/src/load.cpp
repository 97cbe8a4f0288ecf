// Reading mesh files through assimp, and mesh source strings.
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cctype>
#include <charconv>
#include <cstring>
#include <algorithm>
#include <exception>
#include <fstream>
#include <sstream>
#include <vector>
#include <system_error>

#include "lungstream/mesh/mesh.h"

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

// assimp reports a binary STL whose facet count disagrees with its size only
// as an unknown representation; say what is wrong instead.
Status check_binary_stl(const fs::path& path, std::uintmax_t size) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".stl") return Ok{};
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  const auto got = std::size_t(in.gcount());
  // ASCII (or a binary header that starts with "solid"): assimp tells them apart.
  if (got >= 5 && std::string_view(head, 5) == "solid") return Ok{};
  if (got < 84)
    return parse_error(path.string() + ": truncated binary STL: " + std::to_string(size) +
                       " bytes, shorter than the 84-byte header");
  std::uint32_t count = 0;
  std::memcpy(&count, head + 80, 4);
  const std::uintmax_t expected = 84 + 50 * std::uintmax_t(count);
  if (size < expected)
    return parse_error(path.string() + ": truncated binary STL: the header announces " +
                       std::to_string(count) + " triangles (" + std::to_string(expected) +
                       " bytes), the file has " + std::to_string(size));
  return Ok{};
}

// A PLY header names element counts that assimp allocates for before it reads
// a byte of data (and leaks when the data then runs out). Each element needs
// some minimum of bytes: refuse counts the file is too short to hold.
Status check_ply_header(const fs::path& path, std::uintmax_t size) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".ply") return Ok{};
  std::ifstream in(path, std::ios::binary);
  std::string header(std::size_t(std::min<std::uintmax_t>(size, 65536)), '\0');
  in.read(header.data(), std::streamsize(header.size()));
  header.resize(std::size_t(in.gcount()));
  const std::size_t end = header.find("end_header");
  if (header.rfind("ply", 0) != 0 || end == std::string::npos) return Ok{};  // assimp says what is wrong
  const std::size_t data_start = header.find('\n', end);
  if (data_start == std::string::npos) return Ok{};
  auto scalar_bytes = [](const std::string& type) -> std::uintmax_t {
    if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
    if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
    if (type == "double" || type == "float64") return 8;
    return 4;
  };
  std::istringstream lines(header.substr(0, end));
  std::string line, format;
  std::vector<std::pair<std::string, std::uintmax_t>> elements;  // name, count
  std::vector<std::uintmax_t> element_bytes;                      // minimum bytes of one element
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "format") {
      words >> format;
    } else if (word == "element") {
      std::string name;
      std::uintmax_t count = 0;
      if (!(words >> name >> count))
        return parse_error(path.string() + ": malformed PLY header line '" + line + "'");
      elements.emplace_back(name, count);
      element_bytes.push_back(0);
    } else if (word == "property" && !element_bytes.empty()) {
      std::string type;
      words >> type;
      if (type == "list") words >> type;  // the count's type: an empty list still has it
      // ASCII: at least one digit and a separator per property.
      element_bytes.back() += format == "ascii" ? 2 : scalar_bytes(type);
    }
  }
  const std::uintmax_t available = size - (data_start + 1);
  std::uintmax_t needed = 0;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const std::uintmax_t per = std::max<std::uintmax_t>(element_bytes[e], 1);
    if (elements[e].second > available / per || needed + elements[e].second * per > available)
      return parse_error(path.string() + ": the PLY header announces " + std::to_string(elements[e].second) +
                         " " + elements[e].first + " elements, more than the " + std::to_string(available) +
                         " bytes after it can hold");
    needed += elements[e].second * per;
  }
  return Ok{};
}

Status check_file(const fs::path& path, const LoadOptions& options) {
  const std::string name = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return io_error(name + ": no such file");
  if (fs::is_directory(status)) return io_error(name + ": is a directory, not a mesh file");
  if (!fs::is_regular_file(status)) return io_error(name + ": not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return io_error(name + ": cannot read its size: " + ec.message());
  if (size == 0) return parse_error(name + ": empty file");
  if (size > options.max_file_bytes)
    return parse_error(name + ": " + std::to_string(size) + " bytes, more than the limit of " +
                       std::to_string(options.max_file_bytes));
  if (!std::ifstream(path, std::ios::binary)) return io_error(name + ": cannot open for reading");
  if (auto stl = check_binary_stl(path, size); !stl) return stl;
  return check_ply_header(path, size);
}

}  // namespace

Result<LoadedMesh> load_file(const fs::path& path, const LoadOptions& options) {
  if (auto status = check_file(path, options); !status) return status.error();
  const std::string name = path.string();
  std::vector<float> positions;
  std::vector<std::uint32_t> indices;
  std::size_t skipped = 0;
  try {
    Assimp::Importer importer;
    // Validation first, so later steps never see an index out of range.
    // Node transforms are baked in; welding and degenerate removal are ours.
    const aiScene* scene = importer.ReadFile(
        name, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_PreTransformVertices);
    if (scene == nullptr) return parse_error(name + ": " + one_line(importer.GetErrorString()));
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
  if (loaded) loaded->report.non_triangles_skipped = skipped;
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
  loaded.report.input_vertices = mesh->vertex_count();
  loaded.report.input_triangles = mesh->triangle_count();
  loaded.mesh = std::move(*mesh);
  loaded.report.topology = analyze(loaded.mesh);
  return loaded;
}

}  // namespace lungstream::mesh
