// The codec on the protocol messages: StreamInfo in, Frame in and out.
#include <cmath>
#include <string>

#include "lungstream/codec/codec.h"

namespace lungstream::codec {

namespace {
Error stream_error(const std::string& why) { return parse_error("StreamInfo: " + why); }
}  // namespace

Result<v1::StreamInfo> describe_stream(const StreamSetup& setup) {
  if (Status s = validate(setup.grid); !s) return s.error();
  if (setup.stream_id.empty()) return invalid_argument("describe_stream: empty stream id");
  if (setup.basis && setup.basis->vertex_count() != setup.vertex_count)
    return invalid_argument("describe_stream: the basis does not match the vertex count");
  std::vector<std::uint8_t> topology(topology_bound(setup.indices.size(), setup.vertex_count));
  const Result<std::size_t> t = encode_topology(setup.indices, setup.vertex_count, topology);
  if (!t) return t.error();

  v1::StreamInfo info;
  info.set_stream_id(setup.stream_id);
  info.set_protocol_version(proto::kProtocolVersion);
  info.set_vertex_count(setup.vertex_count);
  info.set_triangle_count(static_cast<std::uint32_t>(setup.indices.size() / 3));
  info.set_topology(topology.data(), *t);
  v1::QuantizationGrid* grid = info.mutable_grid();
  grid->set_origin_x_mm(setup.grid.origin_mm[0]);
  grid->set_origin_y_mm(setup.grid.origin_mm[1]);
  grid->set_origin_z_mm(setup.grid.origin_mm[2]);
  grid->set_step_mm(setup.grid.step_mm);
  info.set_units(v1::LENGTH_UNIT_MILLIMETRE);
  info.set_frame_rate_hz(setup.frame_rate_hz);
  v1::CodecParameters* codec = info.mutable_codec();
  codec->set_id(v1::CODEC_ID_LUNGSTREAM_GRID);
  codec->set_format_version(kFormatVersion);
  codec->set_keyframe_interval_frames(setup.keyframe_interval_frames);
  if (setup.basis) {
    std::vector<std::uint8_t> basis(basis_bound(setup.vertex_count, setup.basis->field_count()));
    const Result<std::size_t> b = encode_basis(*setup.basis, basis);
    if (!b) return b.error();
    codec->set_basis(basis.data(), *b);
  }
  return info;
}

Result<StreamDecoder> StreamDecoder::create(const v1::StreamInfo& info) {
  if (info.protocol_version() != proto::kProtocolVersion)
    return stream_error("protocol version " + std::to_string(info.protocol_version()) +
                        " is not the supported " + std::to_string(proto::kProtocolVersion));
  if (info.stream_id().empty()) return stream_error("empty stream id");
  if (info.codec().id() != v1::CODEC_ID_LUNGSTREAM_GRID)
    return stream_error("unknown codec id " + std::to_string(info.codec().id()));
  if (info.codec().format_version() != kFormatVersion)
    return stream_error("codec format version " + std::to_string(info.codec().format_version()) +
                        " is not the supported " + std::to_string(kFormatVersion));
  if (info.units() != v1::LENGTH_UNIT_MILLIMETRE) return stream_error("units are not millimetres");
  if (info.vertex_count() == 0 || info.vertex_count() > kMaxVertexCount)
    return stream_error("vertex count " + std::to_string(info.vertex_count()) + " is outside [1, " +
                        std::to_string(kMaxVertexCount) + "]");
  Grid grid;
  grid.origin_mm = {info.grid().origin_x_mm(), info.grid().origin_y_mm(),
                    info.grid().origin_z_mm()};
  grid.step_mm = info.grid().step_mm();
  if (Status s = validate(grid); !s) return stream_error(s.error().message);

  const auto topology = std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(info.topology().data()), info.topology().size());
  const Result<TopologyInfo> t = read_topology_info(topology);
  if (!t) return t.error();
  if (t->vertex_count != info.vertex_count() || t->triangle_count != info.triangle_count())
    return stream_error("topology counts (" + std::to_string(t->vertex_count) + " vertices, " +
                        std::to_string(t->triangle_count) +
                        " triangles) differ from the message's");

  StreamDecoder d;
  d.stream_id_ = info.stream_id();
  d.vertex_count_ = info.vertex_count();
  d.grid_ = grid;
  d.indices_.resize(std::size_t{t->triangle_count} * 3);
  if (Status s = decode_topology(topology, d.indices_); !s) return s.error();
  if (!info.codec().basis().empty()) {
    const auto bytes = std::span<const std::uint8_t>(
        reinterpret_cast<const std::uint8_t*>(info.codec().basis().data()),
        info.codec().basis().size());
    Result<Basis> basis = decode_basis(bytes, d.vertex_count_);
    if (!basis) return basis.error();
    d.basis_ = std::make_unique<Basis>(std::move(basis).value());
  }
  d.decoder_ = std::make_unique<FrameDecoder>(d.vertex_count_, d.basis_.get());
  return d;
}

Result<StreamDecoder::Decoded> StreamDecoder::decode(const v1::Frame& frame,
                                                     std::span<const std::int32_t> reference,
                                                     std::span<std::int32_t> out) {
  if (frame.protocol_version() != proto::kProtocolVersion)
    return parse_error("Frame: protocol version " + std::to_string(frame.protocol_version()) +
                       " is not the supported " + std::to_string(proto::kProtocolVersion));
  if (frame.stream_id() != stream_id_)
    return invalid_argument("Frame " + std::to_string(frame.seq()) + ": stream id '" +
                            frame.stream_id() + "' is not '" + stream_id_ + "'");
  const auto payload = std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(frame.payload().data()), frame.payload().size());
  const Result<FrameInfo> info = read_frame_info(payload);
  if (!info) return info.error();
  const std::string name = "Frame " + std::to_string(frame.seq());
  switch (frame.kind()) {
    case v1::FRAME_KIND_KEYFRAME:
      if (info->needs_reference())
        return parse_error(name + ": a keyframe whose payload needs a reference frame");
      break;
    case v1::FRAME_KIND_PREDICTED:
      break;
    default:
      return parse_error(name + ": unknown frame kind " + std::to_string(frame.kind()));
  }
  if (info->needs_reference()) {
    if (frame.predicted_from() >= frame.seq())
      return parse_error(name + ": predicted from frame " + std::to_string(frame.predicted_from()) +
                         ", which is not earlier");
  } else if (frame.predicted_from() != frame.seq()) {
    return parse_error(name + ": needs no reference but names frame " +
                       std::to_string(frame.predicted_from()));
  }
  if (Status s = decoder_->decode(payload, reference, out); !s) return s.error();
  Decoded d;
  d.checksum = checksum(out);
  d.checksum_matches = d.checksum == frame.checksum();
  return d;
}

StreamEncoder::StreamEncoder(std::string stream_id, std::uint32_t vertex_count, const Basis* basis)
    : stream_id_(std::move(stream_id)),
      encoder_(vertex_count, basis),
      buffer_(frame_bound(vertex_count, basis ? basis->field_count() : 0)) {}

Result<v1::Frame> StreamEncoder::encode(std::uint64_t seq, std::span<const std::int32_t> q,
                                        std::span<const std::int32_t> reference,
                                        std::uint64_t reference_seq) {
  const bool keyframe = reference.empty();
  if (!keyframe && reference_seq >= seq)
    return invalid_argument("StreamEncoder: reference frame " + std::to_string(reference_seq) +
                            " is not before frame " + std::to_string(seq));
  const Result<std::size_t> n = keyframe ? encoder_.encode_keyframe(q, buffer_)
                                         : encoder_.encode_predicted(q, reference, buffer_);
  if (!n) return n.error();
  const Result<FrameInfo> info = read_frame_info(std::span<const std::uint8_t>(buffer_.data(), *n));
  if (!info) throw std::logic_error("StreamEncoder: the encoder wrote an unreadable header");
  v1::Frame frame;
  frame.set_stream_id(stream_id_);
  frame.set_protocol_version(proto::kProtocolVersion);
  frame.set_seq(seq);
  frame.set_kind(keyframe ? v1::FRAME_KIND_KEYFRAME : v1::FRAME_KIND_PREDICTED);
  frame.set_predicted_from(info->needs_reference() ? reference_seq : seq);
  frame.set_payload(buffer_.data(), *n);
  frame.set_checksum(checksum(q));
  return frame;
}

}  // namespace lungstream::codec
