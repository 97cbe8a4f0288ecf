// Topology format: version u8 | vertex_count u32 | triangle_count u32 |
// section holding meshoptimizer's index codec stream of the triangle list.
#include <meshoptimizer.h>

#include <string>

#include "lungstream/codec/codec.h"
#include "section.h"

namespace lungstream::codec {

using detail::ByteReader;
using detail::ByteWriter;

namespace {
constexpr std::size_t kTopologyHeaderBytes = 9;

// The meshoptimizer stream for this many indices is never larger than this.
std::size_t index_stream_bound(std::size_t index_count, std::size_t vertex_count) {
  return meshopt_encodeIndexBufferBound(index_count, vertex_count);
}
}  // namespace

std::size_t topology_bound(std::size_t index_count, std::size_t vertex_count) {
  return kTopologyHeaderBytes +
         detail::section_bound(index_stream_bound(index_count, vertex_count));
}

Result<std::size_t> encode_topology(std::span<const std::uint32_t> indices,
                                    std::uint32_t vertex_count, std::span<std::uint8_t> out) {
  if (indices.size() % 3 != 0 || indices.size() / 3 > kMaxTriangleCount)
    return invalid_argument("encode_topology: " + std::to_string(indices.size()) +
                            " indices is not a triangle list of at most " +
                            std::to_string(kMaxTriangleCount) + " triangles");
  if (vertex_count == 0 || vertex_count > kMaxVertexCount)
    return invalid_argument("encode_topology: vertex count " + std::to_string(vertex_count) +
                            " is outside [1, " + std::to_string(kMaxVertexCount) + "]");
  for (std::uint32_t i : indices)
    if (i >= vertex_count)
      return invalid_argument("encode_topology: index " + std::to_string(i) +
                              " is not below the vertex count " + std::to_string(vertex_count));
  if (out.size() < topology_bound(indices.size(), vertex_count))
    return invalid_argument("encode_topology: output smaller than topology_bound()");

  std::vector<std::uint8_t> stream(index_stream_bound(indices.size(), vertex_count));
  const std::size_t n =
      meshopt_encodeIndexBuffer(stream.data(), stream.size(), indices.data(), indices.size());
  if (n == 0 && !indices.empty())
    throw std::logic_error("meshopt_encodeIndexBuffer: bound too small");
  stream.resize(n);

  ByteWriter w(out);
  w.put_u8(kFormatVersion);
  w.put_u32(vertex_count);
  w.put_u32(static_cast<std::uint32_t>(indices.size() / 3));
  const detail::CCtxPtr cctx = detail::make_cctx();
  if (!detail::write_section(w, stream, cctx.get()))
    throw std::logic_error("encode_topology: topology_bound() too small");
  return w.size();
}

Result<TopologyInfo> read_topology_info(std::span<const std::uint8_t> data) {
  ByteReader r(data);
  std::uint8_t version = 0;
  TopologyInfo info;
  if (!r.get_u8(version) || !r.get_u32(info.vertex_count) || !r.get_u32(info.triangle_count))
    return parse_error("topology: truncated header (" + std::to_string(data.size()) + " bytes)");
  if (version != kFormatVersion)
    return parse_error("topology: format version " + std::to_string(version) +
                       " is not the supported " + std::to_string(kFormatVersion));
  if (info.vertex_count == 0 || info.vertex_count > kMaxVertexCount)
    return parse_error("topology: vertex count " + std::to_string(info.vertex_count) +
                       " is outside [1, " + std::to_string(kMaxVertexCount) + "]");
  if (info.triangle_count > kMaxTriangleCount)
    return parse_error("topology: triangle count " + std::to_string(info.triangle_count) +
                       " exceeds the limit of " + std::to_string(kMaxTriangleCount));
  return info;
}

Status decode_topology(std::span<const std::uint8_t> data, std::span<std::uint32_t> indices) {
  const Result<TopologyInfo> info = read_topology_info(data);
  if (!info) return info.error();
  const std::size_t index_count = std::size_t{info->triangle_count} * 3;
  if (indices.size() != index_count)
    return invalid_argument("decode_topology: output holds " + std::to_string(indices.size()) +
                            " indices, the topology " + std::to_string(index_count));
  ByteReader r(data.subspan(kTopologyHeaderBytes));
  std::vector<std::uint8_t> scratch;
  const detail::DCtxPtr dctx = detail::make_dctx();
  const auto stream = detail::read_section(r, index_stream_bound(index_count, info->vertex_count),
                                           scratch, dctx.get(), "topology");
  if (!stream) return stream.error();
  if (r.remaining() != 0)
    return parse_error("topology: " + std::to_string(r.remaining()) + " trailing bytes");
  if (meshopt_decodeIndexBuffer(indices.data(), index_count, sizeof(std::uint32_t), stream->data(),
                                stream->size()) != 0)
    return parse_error("topology: malformed index stream");
  for (std::uint32_t i : indices)
    if (i >= info->vertex_count)
      return parse_error("topology: index " + std::to_string(i) +
                         " is not below the vertex count " + std::to_string(info->vertex_count));
  return Ok{};
}

}  // namespace lungstream::codec
