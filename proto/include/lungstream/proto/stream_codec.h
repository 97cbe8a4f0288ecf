// The frame codec on the protocol messages: a StreamInfo built from a stream's
// setup and read back into a codec::StreamDecoder, Frames built by and
// decoded through the codec's stream encoder and decoder. The codec itself
// (lungstream/codec/codec.h) knows no messages; this is the only place that
// maps its plain structs to v1::StreamInfo and v1::Frame fields.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "lungstream/codec/codec.h"
#include "lungstream/proto/proto.h"
#include "lungstream/result.h"

namespace lungstream::proto {

// What the codec needs to describe a stream.
struct StreamSetup {
  std::string stream_id;
  codec::Grid grid;
  std::uint32_t vertex_count = 0;
  std::span<const std::uint32_t> indices;  // triangle list
  const codec::Basis* basis = nullptr;     // optional
  double frame_rate_hz = 60.0;
  std::uint32_t keyframe_interval_frames = 60;
};

// A StreamInfo with stream id, protocol version, counts, coded topology, grid,
// units, frame rate and codec parameters filled in; the caller adds the
// anatomical frame, fiducials and breathing. Returns invalid_argument for an
// inconsistent setup (see codec::encode_topology). Allocates the message.
Result<v1::StreamInfo> describe_stream(const StreamSetup& setup);

// Everything a client needs from a StreamInfo, validated.
class StreamDecoder {
 public:
  // Checks the StreamInfo (protocol version, stream id, codec id, units) and
  // creates the codec's decoder from it (codec::StreamDecoder::create: format
  // version, counts against the limits and the bytes that carry them, grid,
  // topology, basis). Returns a parse error naming the first problem.
  // Allocates the indices and the basis, only once the counts passed.
  static Result<StreamDecoder> create(const v1::StreamInfo& info,
                                      const codec::DescriptionLimits& limits = {});

  const std::string& stream_id() const { return stream_id_; }
  std::uint32_t vertex_count() const { return codec_.vertex_count(); }
  const codec::Grid& grid() const { return codec_.grid(); }
  std::span<const std::uint32_t> indices() const { return codec_.indices(); }
  // As codec::StreamDecoder::take_indices.
  std::vector<std::uint32_t> take_indices() { return codec_.take_indices(); }
  const codec::Basis* basis() const { return codec_.basis(); }

  // Checks the frame against the stream (protocol version, stream id, a known
  // kind) and decodes it as codec::StreamDecoder::decode (kind against the
  // payload, predicted_from against seq, the checksum). reference is the
  // reconstructed frame whose seq is frame.predicted_from. Returns a parse or
  // invalid_argument error for a frame that does not belong to the stream or
  // is malformed; a frame whose checksum differs is not an error.
  Result<codec::StreamDecoder::Decoded> decode(const v1::Frame& frame,
                                               std::span<const std::int32_t> reference,
                                               std::span<std::int32_t> out);

 private:
  StreamDecoder(std::string stream_id, codec::StreamDecoder codec);
  std::string stream_id_;
  codec::StreamDecoder codec_;
};

// Encodes the frames of one stream into Frame messages.
class StreamEncoder {
 public:
  // Requirements of codec::FrameEncoder; the basis must outlive the encoder.
  StreamEncoder(std::string stream_id, std::uint32_t vertex_count, const codec::Basis* basis);

  // A Frame with stream id, protocol version, seq, kind, predicted_from,
  // payload and checksum filled in; the caller adds time, phase, volume and
  // pressure. A keyframe when reference is empty, else predicted from the
  // frame reference_seq (< seq) whose reconstruction is reference.
  // Returns invalid_argument for wrong sizes or seqs. Allocates the message;
  // the payload is coded into a buffer made once.
  Result<v1::Frame> encode(std::uint64_t seq, std::span<const std::int32_t> q,
                           std::span<const std::int32_t> reference = {},
                           std::uint64_t reference_seq = 0);

 private:
  std::string stream_id_;
  codec::StreamEncoder encoder_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace lungstream::proto
