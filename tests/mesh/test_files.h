// Files the mesh tests write for themselves: a temporary folder per test and
// closed shapes in every format the loader reads.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "lungstream/mesh/mesh.h"

namespace lungstream::mesh::testing {

namespace fs = std::filesystem;

// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            ("lungstream_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// A refusal of bad input: `code`, one line naming `path` and `reason`.
inline void expect_refused(const Result<LoadedMesh>& r, Error::Code code, const fs::path& path,
                           const std::string& reason) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, code) << r.error().message;
  EXPECT_NE(r.error().message.find(path.string()), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(reason), std::string::npos) << r.error().message;
  EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
}

inline std::string random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string bytes(n, '\0');
  for (char& c : bytes) c = char(rng() & 0xff);
  return bytes;
}

// An axis-aligned box with corners 0 and `side`, outward winding: 8 vertices,
// 12 triangles, volume side^3.
inline Mesh box(float side) {
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.positions.push_back(i & 1 ? side : 0.0f);
    m.positions.push_back(i & 2 ? side : 0.0f);
    m.positions.push_back(i & 4 ? side : 0.0f);
  }
  m.indices = {0, 2, 3, 0, 3, 1,  4, 5, 7, 4, 7, 6,  0, 1, 5, 0, 5, 4,
               2, 6, 7, 2, 7, 3,  0, 4, 6, 0, 6, 2,  1, 3, 7, 1, 7, 5};
  return m;
}

inline std::string obj_text(const Mesh& m) {
  std::string s;
  for (std::size_t v = 0; v < m.vertex_count(); ++v)
    s += "v " + std::to_string(m.positions[3 * v]) + " " + std::to_string(m.positions[3 * v + 1]) +
         " " + std::to_string(m.positions[3 * v + 2]) + "\n";
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    s += "f " + std::to_string(m.indices[3 * t] + 1) + " " + std::to_string(m.indices[3 * t + 1] + 1) +
         " " + std::to_string(m.indices[3 * t + 2] + 1) + "\n";
  return s;
}

inline std::string stl_ascii(const Mesh& m) {
  std::string s = "solid test\n";
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (std::size_t k = 0; k < 3; ++k) {
      const float* p = &m.positions[3 * m.indices[3 * t + k]];
      s += "   vertex " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
           std::to_string(p[2]) + "\n";
    }
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid test\n";
}

// `facets` in the header, however many triangles follow.
inline std::string stl_binary(const Mesh& m, std::uint32_t facets) {
  std::string s(80, ' ');
  s.append(reinterpret_cast<const char*>(&facets), 4);
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (std::size_t k = 0; k < 3; ++k)
      s.append(reinterpret_cast<const char*>(&m.positions[3 * m.indices[3 * t + k]]), 12);
    s.append(2, '\0');
  }
  return s;
}
inline std::string stl_binary(const Mesh& m) { return stl_binary(m, std::uint32_t(m.triangle_count())); }

inline std::string ply_ascii(const Mesh& m) {
  std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(m.vertex_count()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(m.triangle_count()) +
                  "\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t v = 0; v < m.vertex_count(); ++v)
    s += std::to_string(m.positions[3 * v]) + " " + std::to_string(m.positions[3 * v + 1]) + " " +
         std::to_string(m.positions[3 * v + 2]) + "\n";
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    s += "3 " + std::to_string(m.indices[3 * t]) + " " + std::to_string(m.indices[3 * t + 1]) + " " +
         std::to_string(m.indices[3 * t + 2]) + "\n";
  return s;
}

inline std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto n = std::uint32_t(std::uint8_t(bytes[i])) << 16 |
                   std::uint32_t(std::uint8_t(bytes[i + 1])) << 8 | std::uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += table[(n >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    std::uint32_t n = std::uint32_t(std::uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) n |= std::uint32_t(std::uint8_t(bytes[i + 1])) << 8;
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// The glTF buffer of `m`: positions, then indices.
inline std::string gltf_buffer(const Mesh& m) {
  std::string bin(reinterpret_cast<const char*>(m.positions.data()), 4 * m.positions.size());
  bin.append(reinterpret_cast<const char*>(m.indices.data()), 4 * m.indices.size());
  return bin;
}

// A text glTF whose buffer (gltf_buffer) is at `uri`, and whose nodes are
// `nodes` (a JSON list; the default places the mesh once).
inline std::string gltf_text(const Mesh& m, const std::string& uri,
                             const std::string& nodes = "[{\"mesh\":0}]") {
  const std::size_t position_bytes = 4 * m.positions.size();
  const std::size_t buffer_bytes = position_bytes + 4 * m.indices.size();
  const Bounds b = bounds(m.positions);
  auto num = [](double x) { return std::to_string(x); };
  return std::string("{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],") +
         "\"nodes\":" + nodes + ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}," +
         "\"indices\":1,\"mode\":4}]}],\"buffers\":[{\"byteLength\":" + std::to_string(buffer_bytes) +
         ",\"uri\":\"" + uri + "\"}]," +
         "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" +
         std::to_string(position_bytes) + "},{\"buffer\":0,\"byteOffset\":" +
         std::to_string(position_bytes) + ",\"byteLength\":" + std::to_string(4 * m.indices.size()) +
         "}],\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" +
         std::to_string(m.vertex_count()) + ",\"type\":\"VEC3\",\"min\":[" + num(b.min[0]) + "," +
         num(b.min[1]) + "," + num(b.min[2]) + "],\"max\":[" + num(b.max[0]) + "," + num(b.max[1]) +
         "," + num(b.max[2]) + "]},{\"bufferView\":1,\"componentType\":5125,\"count\":" +
         std::to_string(m.indices.size()) + ",\"type\":\"SCALAR\"}]}";
}

// A text glTF with the buffer embedded as a data URI, positions in metres.
inline std::string gltf_text(const Mesh& m) {
  return gltf_text(m, "data:application/octet-stream;base64," + base64(gltf_buffer(m)));
}

}  // namespace lungstream::mesh::testing
