#include "ply_writer.h"

#include <bit>
#include <cstdio>
#include <memory>
#include <vector>

namespace lungstream::client {

Status write_ply(const std::string& path, std::span<const float> positions_mm,
                 std::span<const std::uint32_t> indices, const std::string& comment) {
  static_assert(std::endian::native == std::endian::little, "PLY is written little-endian");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "wb"),
                                                       &std::fclose);
  if (!file) return io_error("cannot write " + path);
  const std::size_t vertices = positions_mm.size() / 3, triangles = indices.size() / 3;
  std::fprintf(file.get(),
               "ply\nformat binary_little_endian 1.0\ncomment %s\nelement vertex %zu\n"
               "property float x\nproperty float y\nproperty float z\nelement face %zu\n"
               "property list uchar uint vertex_indices\nend_header\n",
               comment.c_str(), vertices, triangles);
  std::fwrite(positions_mm.data(), sizeof(float), positions_mm.size(), file.get());
  // Each face: a count byte and three indices, 13 bytes, written in blocks.
  std::vector<unsigned char> block;
  block.reserve(13 * 4096);
  for (std::size_t t = 0; t < triangles; ++t) {
    block.push_back(3);
    const auto* corner = reinterpret_cast<const unsigned char*>(&indices[3 * t]);
    block.insert(block.end(), corner, corner + 12);
    if (block.size() >= 13 * 4096 || t + 1 == triangles) {
      std::fwrite(block.data(), 1, block.size(), file.get());
      block.clear();
    }
  }
  const bool failed = std::ferror(file.get()) != 0;
  // fclose flushes: a full disk may only show here.
  if (std::fclose(file.release()) != 0 || failed) return io_error("cannot write " + path);
  return Ok{};
}

}  // namespace lungstream::client
