// Writing meshes as OBJ, binary PLY and GLB (mesh.h, write_file).
#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lungstream/mesh/mesh.h"

namespace lungstream::mesh {
namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little,
              "PLY and GLB are written little endian straight from memory");

namespace {

Status finish(std::ofstream& out, const fs::path& path) {
  out.flush();
  if (!out) return io_error(path.string() + ": write failed");
  return Ok{};
}

void put_float(std::string& line, float value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  line.append(buffer, result.ptr);
}

Status write_obj(const Mesh& mesh, const fs::path& path, std::ofstream& out) {
  out << "# lungstream mesh: " << mesh.vertex_count() << " vertices, " << mesh.triangle_count()
      << " triangles, millimetres, LPS (+x left, +y posterior, +z superior)\n";
  std::string line;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    line = "v";
    for (std::size_t k = 0; k < 3; ++k) {
      line += ' ';
      put_float(line, mesh.positions[3 * v + k]);
    }
    line += '\n';
    out << line;
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    out << "f " << mesh.indices[3 * t] + 1 << ' ' << mesh.indices[3 * t + 1] + 1 << ' '
        << mesh.indices[3 * t + 2] + 1 << '\n';
  return finish(out, path);
}

Status write_ply(const Mesh& mesh, const fs::path& path, std::ofstream& out) {
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment lungstream mesh, millimetres, LPS (+x left, +y posterior, +z superior)\n"
      << "element vertex " << mesh.vertex_count() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.triangle_count() << "\n"
      << "property list uchar uint vertex_indices\nend_header\n";
  out.write(reinterpret_cast<const char*>(mesh.positions.data()),
            std::streamsize(mesh.positions.size() * sizeof(float)));
  // 13 bytes a face: the count, then three indices.
  std::vector<char> faces(13 * mesh.triangle_count());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    faces[13 * t] = 3;
    std::memcpy(&faces[13 * t + 1], &mesh.indices[3 * t], 12);
  }
  out.write(faces.data(), std::streamsize(faces.size()));
  return finish(out, path);
}

Status write_glb(const Mesh& mesh, const fs::path& path, std::ofstream& out) {
  // glTF lengths are metres: positions are written as mm / 1000.
  std::vector<float> metres(mesh.positions.size());
  std::transform(mesh.positions.begin(), mesh.positions.end(), metres.begin(),
                 [](float mm) { return float(double(mm) / 1000.0); });
  const Bounds b = bounds(metres);
  const std::size_t position_bytes = metres.size() * sizeof(float);
  const std::size_t index_bytes = mesh.indices.size() * sizeof(std::uint32_t);
  nlohmann::json json = {
      {"asset",
       {{"version", "2.0"},
        {"generator", "lungstream-mesh"},
        {"extras", {{"lungstream", {{"units", "m"}, {"frame", "LPS"}}}}}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes",
       {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 4}}}}}}},
      {"buffers", {{{"byteLength", position_bytes + index_bytes}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", position_bytes}, {"target", 34962}},
        {{"buffer", 0},
         {"byteOffset", position_bytes},
         {"byteLength", index_bytes},
         {"target", 34963}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", mesh.vertex_count()},
         {"type", "VEC3"},
         {"min", {b.min[0], b.min[1], b.min[2]}},
         {"max", {b.max[0], b.max[1], b.max[2]}}},
        {{"bufferView", 1},
         {"componentType", 5125},
         {"count", mesh.indices.size()},
         {"type", "SCALAR"}}}}};
  std::string text = json.dump();
  text.resize((text.size() + 3) / 4 * 4, ' ');
  const std::size_t bin_bytes = (position_bytes + index_bytes + 3) / 4 * 4;
  const std::size_t total = 12 + 8 + text.size() + 8 + bin_bytes;
  auto put32 = [&out](std::size_t value) {
    const auto word = std::uint32_t(value);
    out.write(reinterpret_cast<const char*>(&word), 4);
  };
  if (total > 0xffffffffu) return io_error(path.string() + ": too large for GLB (4 GiB limit)");
  put32(0x46546C67);  // "glTF"
  put32(2);
  put32(total);
  put32(text.size());
  put32(0x4E4F534A);  // "JSON"
  out.write(text.data(), std::streamsize(text.size()));
  put32(bin_bytes);
  put32(0x004E4942);  // "BIN\0"
  out.write(reinterpret_cast<const char*>(metres.data()), std::streamsize(position_bytes));
  out.write(reinterpret_cast<const char*>(mesh.indices.data()), std::streamsize(index_bytes));
  const char zeros[4] = {0, 0, 0, 0};
  out.write(zeros, std::streamsize(bin_bytes - position_bytes - index_bytes));
  return finish(out, path);
}

}  // namespace

Result<FileFormat> format_for_path(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".obj") return FileFormat::obj;
  if (ext == ".ply") return FileFormat::ply;
  if (ext == ".glb") return FileFormat::glb;
  return invalid_argument(path.string() + ": can write .obj, .ply or .glb, not '" + ext + "'");
}

Status write_file(const Mesh& mesh, const fs::path& path) {
  auto format = format_for_path(path);
  if (!format) return format.error();
  return write_file(mesh, path, *format);
}

Status write_file(const Mesh& mesh, const fs::path& path, FileFormat format) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return io_error(path.string() + ": cannot open for writing");
  switch (format) {
    case FileFormat::obj: return write_obj(mesh, path, out);
    case FileFormat::ply: return write_ply(mesh, path, out);
    case FileFormat::glb: return write_glb(mesh, path, out);
  }
  return io_error(path.string() + ": unknown format");
}

}  // namespace lungstream::mesh
