// StreamInfo and Frame fields to and from the codec's plain structs.
#include "lungstream/proto/stream_codec.h"

#include <string>
#include <utility>

namespace lungstream::proto {

namespace {

Error stream_error(const std::string& why) { return parse_error("StreamInfo: " + why); }

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

Result<v1::StreamInfo> describe_stream(const StreamSetup& setup) {
  if (Status s = codec::validate(setup.grid); !s) return s.error();
  if (setup.stream_id.empty()) return invalid_argument("describe_stream: empty stream id");
  if (setup.basis && setup.basis->vertex_count() != setup.vertex_count)
    return invalid_argument("describe_stream: the basis does not match the vertex count");
  std::vector<std::uint8_t> topology(
      codec::topology_bound(setup.indices.size(), setup.vertex_count));
  const Result<std::size_t> t = codec::encode_topology(setup.indices, setup.vertex_count, topology);
  if (!t) return t.error();

  v1::StreamInfo info;
  info.set_stream_id(setup.stream_id);
  info.set_protocol_version(kProtocolVersion);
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
  codec->set_format_version(codec::kFormatVersion);
  codec->set_keyframe_interval_frames(setup.keyframe_interval_frames);
  if (setup.basis) {
    std::vector<std::uint8_t> basis(
        codec::basis_bound(setup.vertex_count, setup.basis->field_count()));
    const Result<std::size_t> b = codec::encode_basis(*setup.basis, basis);
    if (!b) return b.error();
    codec->set_basis(basis.data(), *b);
  }
  return info;
}

StreamDecoder::StreamDecoder(std::string stream_id, codec::StreamDecoder codec)
    : stream_id_(std::move(stream_id)), codec_(std::move(codec)) {}

Result<StreamDecoder> StreamDecoder::create(const v1::StreamInfo& info,
                                            const codec::DescriptionLimits& limits) {
  if (info.protocol_version() != kProtocolVersion)
    return stream_error("protocol version " + std::to_string(info.protocol_version()) +
                        " is not the supported " + std::to_string(kProtocolVersion));
  if (info.stream_id().empty()) return stream_error("empty stream id");
  if (info.codec().id() != v1::CODEC_ID_LUNGSTREAM_GRID)
    return stream_error("unknown codec id " + std::to_string(info.codec().id()));
  if (info.units() != v1::LENGTH_UNIT_MILLIMETRE) return stream_error("units are not millimetres");

  codec::StreamParams params;
  params.format_version = info.codec().format_version();
  params.vertex_count = info.vertex_count();
  params.triangle_count = info.triangle_count();
  params.grid.origin_mm = {info.grid().origin_x_mm(), info.grid().origin_y_mm(),
                           info.grid().origin_z_mm()};
  params.grid.step_mm = info.grid().step_mm();
  params.topology = bytes_of(info.topology());
  params.basis = bytes_of(info.codec().basis());
  params.limits = limits;
  Result<codec::StreamDecoder> decoder = codec::StreamDecoder::create(params);
  if (!decoder) return decoder.error();
  return StreamDecoder(info.stream_id(), std::move(decoder).value());
}

Result<codec::StreamDecoder::Decoded> StreamDecoder::decode(const v1::Frame& frame,
                                                            std::span<const std::int32_t> reference,
                                                            std::span<std::int32_t> out) {
  if (frame.protocol_version() != kProtocolVersion)
    return parse_error("Frame: protocol version " + std::to_string(frame.protocol_version()) +
                       " is not the supported " + std::to_string(kProtocolVersion));
  if (frame.stream_id() != stream_id_)
    return invalid_argument("Frame " + std::to_string(frame.seq()) + ": stream id '" +
                            frame.stream_id() + "' is not '" + stream_id_ + "'");
  codec::FrameHeader header;
  switch (frame.kind()) {
    case v1::FRAME_KIND_KEYFRAME:
      header.kind = codec::FrameKind::keyframe;
      break;
    case v1::FRAME_KIND_PREDICTED:
      header.kind = codec::FrameKind::predicted;
      break;
    default:
      return parse_error("Frame " + std::to_string(frame.seq()) + ": unknown frame kind " +
                         std::to_string(frame.kind()));
  }
  header.seq = frame.seq();
  header.predicted_from = frame.predicted_from();
  header.checksum = frame.checksum();
  return codec_.decode(header, bytes_of(frame.payload()), reference, out);
}

StreamEncoder::StreamEncoder(std::string stream_id, std::uint32_t vertex_count,
                             const codec::Basis* basis)
    : stream_id_(std::move(stream_id)),
      encoder_(vertex_count, basis),
      buffer_(codec::frame_bound(vertex_count, basis ? basis->field_count() : 0)) {}

Result<v1::Frame> StreamEncoder::encode(std::uint64_t seq, std::span<const std::int32_t> q,
                                        std::span<const std::int32_t> reference,
                                        std::uint64_t reference_seq) {
  const Result<codec::StreamEncoder::Encoded> e =
      encoder_.encode(seq, q, reference, reference_seq, buffer_);
  if (!e) return e.error();
  v1::Frame frame;
  frame.set_stream_id(stream_id_);
  frame.set_protocol_version(kProtocolVersion);
  frame.set_seq(e->header.seq);
  frame.set_kind(e->header.kind == codec::FrameKind::keyframe ? v1::FRAME_KIND_KEYFRAME
                                                              : v1::FRAME_KIND_PREDICTED);
  frame.set_predicted_from(e->header.predicted_from);
  frame.set_payload(buffer_.data(), e->payload_size);
  frame.set_checksum(e->header.checksum);
  return frame;
}

}  // namespace lungstream::proto
