// glTF files: a text .gltf read whole, and GLB, the binary container, whose
// header and chunk lengths are checked against the file's size first (assimp
// allocates the JSON chunk's claimed length before reading it); then the JSON
// as glTF, with the BIN chunk's length for the buffer that has no uri.
#include <cstring>
#include <fstream>
#include <string>

#include "format_limits.h"

namespace lungstream::mesh {
namespace fs = std::filesystem;

namespace {

constexpr std::uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;   // "BIN\0"

std::uint32_t u32_at(const char* bytes) {
  std::uint32_t value = 0;
  std::memcpy(&value, bytes, 4);
  return value;
}

}  // namespace

Status check_glb_limits(const fs::path& path, std::uintmax_t size, const LoadOptions& options) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  char head[20] = {};
  in.read(head, sizeof head);
  if (std::size_t(in.gcount()) < sizeof head)
    return parse_error(name + ": truncated GLB: " + std::to_string(size) +
                       " bytes, shorter than its 12-byte header and first chunk header");
  const std::uint32_t version = u32_at(head + 4), length = u32_at(head + 8);
  const std::uint32_t json_length = u32_at(head + 12), json_type = u32_at(head + 16);
  if (version != 2)
    return parse_error(name + ": GLB version " + std::to_string(version) + "; only 2 is read");
  if (length > size || length < sizeof head)
    return parse_error(name + ": the GLB header claims " + std::to_string(length) +
                       " bytes, the file has " + std::to_string(size));
  if (json_type != kJsonChunk) return parse_error(name + ": the first GLB chunk is not JSON");
  if (json_length > length - sizeof head)
    return parse_error(name + ": the GLB JSON chunk claims " + std::to_string(json_length) +
                       " bytes, the file holds " + std::to_string(length - sizeof head) +
                       " after its header");
  std::string json(json_length, '\0');
  in.read(json.data(), std::streamsize(json.size()));
  if (std::size_t(in.gcount()) != json.size())
    return io_error(name + ": cannot read its JSON chunk");

  // An optional BIN chunk follows; a buffer without a uri is its bytes.
  const std::uint64_t bin_header = std::uint64_t{sizeof head} + json_length;
  if (bin_header + 8 > length) return check_gltf_json(path, json, nullptr, options);
  char chunk[8] = {};
  in.read(chunk, sizeof chunk);
  if (std::size_t(in.gcount()) != sizeof chunk)
    return io_error(name + ": cannot read its BIN chunk header");
  const std::uint64_t bin_length = u32_at(chunk);
  if (u32_at(chunk + 4) != kBinChunk) return check_gltf_json(path, json, nullptr, options);
  if (bin_length > length - bin_header - 8)
    return parse_error(name + ": the GLB BIN chunk claims " + std::to_string(bin_length) +
                       " bytes, the file holds " + std::to_string(length - bin_header - 8) +
                       " after its header");
  return check_gltf_json(path, json, &bin_length, options);
}

Status check_gltf_limits(const fs::path& path, std::uintmax_t size, const LoadOptions& options) {
  std::string json(std::size_t(size), '\0');
  std::ifstream in(path, std::ios::binary);
  in.read(json.data(), std::streamsize(json.size()));
  if (std::size_t(in.gcount()) != json.size()) return io_error(path.string() + ": cannot be read");
  return check_gltf_json(path, json, nullptr, options);
}

}  // namespace lungstream::mesh
