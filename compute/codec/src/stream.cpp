// One stream's frames: its description decoded once, then each frame's
// header checked against its payload.
#include <stdexcept>
#include <string>

#include "lungstream/codec/codec.h"

namespace lungstream::codec {

namespace {
Error stream_error(const std::string& why) { return parse_error("stream: " + why); }
}  // namespace

Result<StreamDecoder> StreamDecoder::create(const StreamParams& params) {
  if (params.format_version != kFormatVersion)
    return stream_error("codec format version " + std::to_string(params.format_version) +
                        " is not the supported " + std::to_string(kFormatVersion));
  if (params.vertex_count == 0 || params.vertex_count > kMaxVertexCount)
    return stream_error("vertex count " + std::to_string(params.vertex_count) + " is outside [1, " +
                        std::to_string(kMaxVertexCount) + "]");
  if (params.vertex_count > params.limits.max_vertices)
    return stream_error(std::to_string(params.vertex_count) +
                        " vertices, more than this decoder's limit of " +
                        std::to_string(params.limits.max_vertices));
  if (params.triangle_count > params.limits.max_triangles)
    return stream_error(std::to_string(params.triangle_count) +
                        " triangles, more than this decoder's limit of " +
                        std::to_string(params.limits.max_triangles));
  if (Status s = validate(params.grid); !s) return stream_error(s.error().message);

  const Result<TopologyInfo> t = read_topology_info(params.topology);
  if (!t) return t.error();
  if (t->vertex_count != params.vertex_count || t->triangle_count != params.triangle_count)
    return stream_error("topology counts (" + std::to_string(t->vertex_count) + " vertices, " +
                        std::to_string(t->triangle_count) +
                        " triangles) differ from the stream's");
  // A mesh has no unused vertices (meshes are cleaned), so the triangles,
  // which the topology's bytes carry, bound the vertex count too.
  if (std::size_t{params.vertex_count} > std::size_t{t->triangle_count} * 3)
    return stream_error(std::to_string(params.vertex_count) + " vertices for " +
                        std::to_string(t->triangle_count) + " triangles: some used by none");

  StreamDecoder d;
  d.vertex_count_ = params.vertex_count;
  d.grid_ = params.grid;
  d.indices_.resize(std::size_t{t->triangle_count} * 3);
  if (Status s = decode_topology(params.topology, d.indices_); !s) return s.error();
  if (!params.basis.empty()) {
    Result<Basis> basis = decode_basis(params.basis, d.vertex_count_);
    if (!basis) return basis.error();
    d.basis_ = std::make_unique<Basis>(std::move(basis).value());
  }
  d.decoder_ = std::make_unique<FrameDecoder>(d.vertex_count_, d.basis_.get());
  return d;
}

Result<StreamDecoder::Decoded> StreamDecoder::decode(const FrameHeader& header,
                                                     std::span<const std::uint8_t> payload,
                                                     std::span<const std::int32_t> reference,
                                                     std::span<std::int32_t> out) {
  const Result<FrameInfo> info = read_frame_info(payload);
  if (!info) return info.error();
  const std::string name = "frame " + std::to_string(header.seq);
  if (header.kind == FrameKind::keyframe && info->needs_reference())
    return parse_error(name + ": a keyframe whose payload needs a reference frame");
  if (info->needs_reference()) {
    if (header.predicted_from >= header.seq)
      return parse_error(name + ": predicted from frame " +
                         std::to_string(header.predicted_from) + ", which is not earlier");
  } else if (header.predicted_from != header.seq) {
    return parse_error(name + ": needs no reference but names frame " +
                       std::to_string(header.predicted_from));
  }
  Decoded d;
  if (Status s = decoder_->decode(payload, reference, out, &d.checksum); !s) return s.error();
  d.checksum_matches = d.checksum == header.checksum;
  return d;
}

StreamEncoder::StreamEncoder(std::uint32_t vertex_count, const Basis* basis)
    : encoder_(vertex_count, basis) {}

Result<StreamEncoder::Encoded> StreamEncoder::encode(std::uint64_t seq,
                                                     std::span<const std::int32_t> q,
                                                     std::span<const std::int32_t> reference,
                                                     std::uint64_t reference_seq,
                                                     std::span<std::uint8_t> out) {
  const bool keyframe = reference.empty();
  if (!keyframe && reference_seq >= seq)
    return invalid_argument("StreamEncoder: reference frame " + std::to_string(reference_seq) +
                            " is not before frame " + std::to_string(seq));
  std::uint64_t sum = 0;
  const Result<std::size_t> n = keyframe ? encoder_.encode_keyframe(q, out, &sum)
                                         : encoder_.encode_predicted(q, reference, out, &sum);
  if (!n) return n.error();
  const Result<FrameInfo> info = read_frame_info(out.first(*n));
  if (!info) throw std::logic_error("StreamEncoder: the encoder wrote an unreadable header");
  Encoded e;
  e.header.seq = seq;
  e.header.kind = keyframe ? FrameKind::keyframe : FrameKind::predicted;
  e.header.predicted_from = info->needs_reference() ? reference_seq : seq;
  e.header.checksum = sum;
  e.payload_size = *n;
  return e;
}

}  // namespace lungstream::codec
