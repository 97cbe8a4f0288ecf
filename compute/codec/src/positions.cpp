#include "positions.h"

#include <meshoptimizer.h>

#include <stdexcept>
#include <string>

namespace lungstream::codec::detail {

namespace {
constexpr std::size_t kVertexBytes = 3 * sizeof(std::int32_t);
}

std::size_t positions_section_bound(std::uint32_t vertex_count) {
  return section_bound(meshopt_encodeVertexBufferBound(vertex_count, kVertexBytes));
}

bool write_positions(ByteWriter& out, std::span<const std::int32_t> q,
                     std::vector<std::uint8_t>& scratch, ZSTD_CCtx* cctx) {
  const std::size_t vertex_count = q.size() / 3;
  scratch.resize(meshopt_encodeVertexBufferBound(vertex_count, kVertexBytes));
  const std::size_t n = meshopt_encodeVertexBuffer(scratch.data(), scratch.size(), q.data(),
                                                   vertex_count, kVertexBytes);
  if (n == 0) throw std::logic_error("meshopt_encodeVertexBuffer: bound too small");
  return write_section(out, std::span<const std::uint8_t>(scratch.data(), n), cctx);
}

Status read_positions(ByteReader& in, std::span<std::int32_t> out,
                      std::vector<std::uint8_t>& scratch, ZSTD_DCtx* dctx, std::string_view what) {
  const std::size_t vertex_count = out.size() / 3;
  const auto stream = read_section(in, meshopt_encodeVertexBufferBound(vertex_count, kVertexBytes),
                                   scratch, dctx, what);
  if (!stream) return stream.error();
  if (meshopt_decodeVertexBuffer(out.data(), vertex_count, kVertexBytes, stream->data(),
                                 stream->size()) != 0)
    return parse_error(std::string(what) + ": malformed vertex stream");
  return Ok{};
}

}  // namespace lungstream::codec::detail
