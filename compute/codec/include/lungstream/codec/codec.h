// lungstream::codec: the frame codec of the breathing-lung stream.
//
// Positions travel as integers on a published quantization grid (origin and
// step in millimetres; the error of a quantized position is at most step/2
// per axis). A keyframe is coded alone, or from the stream's deformation basis
// (an anchor shape and a few displacement fields sent once in StreamInfo,
// evaluated in integer arithmetic). A predicted frame is coded from the basis
// or from an earlier reconstructed frame. Either way the payload carries the
// exact residual on the grid, so every decoder reconstructs the encoder's
// integers bit for bit, on every platform, however many frames pass.
//
// The codec knows only positions (float xyz in mm, or quantized int32 xyz,
// three values per vertex, x y z interleaved) and uint32 triangle indices.
//
// Every encoded format (topology, basis, frame payload) starts with the
// version byte kFormatVersion; decoders refuse other versions, truncated
// input and trailing bytes. Decoders are safe to use for untrusted input:
// every count and length is checked against what the caller expects (the
// stream's vertex count) and against the limits below before anything is
// allocated, and bad input returns a parse error, never undefined behaviour.
// Encoders and decoders work on caller-owned buffers; *_bound() gives the
// worst-case encoded size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "lungstream/huge_pages.h"
#include "lungstream/result.h"

namespace lungstream::codec {

// The version byte that starts every topology, basis and frame payload.
inline constexpr std::uint8_t kFormatVersion = 1;

// Limits a decoder enforces before it allocates.
inline constexpr std::uint32_t kMaxVertexCount = 1u << 24;    // 16M vertices, 192 MiB per frame
inline constexpr std::uint32_t kMaxTriangleCount = 1u << 25;  // 32M triangles
inline constexpr std::uint32_t kMaxBasisFields = 8;
// A basis decodes to at most this many times its coded bytes, so a few
// kilobytes never claim hundreds of megabytes of displacement fields (a real
// basis holds the mesh's own shape and smooth fields: tests/codec measures
// about 10). A topology has no such bound (a regular mesh's compresses
// thousands of times); the decoder's triangle limit bounds it.
inline constexpr std::size_t kMaxBasisExpansion = 256;

inline constexpr double kDefaultStepMm = 0.1;

// ---------------------------------------------------------------------------
// Quantization grid

// Quantized coordinate q stands for origin_mm[axis] + q * step_mm.
struct Grid {
  std::array<double, 3> origin_mm{0.0, 0.0, 0.0};
  double step_mm = kDefaultStepMm;
};

// Returns invalid_argument unless the origin is finite and step_mm lies in
// [1e-6, 1e3].
Status validate(const Grid& grid);

// A grid of the given step whose origin is the centre of the positions'
// bounding box, rounded to a multiple of the step (small integers code best).
// Returns invalid_argument for an invalid step or non-finite positions.
Result<Grid> grid_around(std::span<const float> xyz_mm, double step_mm);

// Rounds each coordinate to the nearest grid point: out[i] = round((xyz[i] -
// origin) / step), ties away from zero. out.size() must equal xyz_mm.size(),
// a multiple of 3. Returns invalid_argument (and leaves out partly written)
// for an invalid grid, a size mismatch, a non-finite coordinate or one whose
// grid coordinate does not fit an int32. Allocates nothing.
Status quantize(const Grid& grid, std::span<const float> xyz_mm, std::span<std::int32_t> out);

// out[i] = origin + q[i] * step (rounded to float). Sizes must be equal
// (throws std::invalid_argument otherwise). Allocates nothing.
void dequantize(const Grid& grid, std::span<const std::int32_t> q, std::span<float> out_mm);

// The checksum every frame carries: XXH64 (seed 0) of the quantized positions
// as little-endian int32 bytes. Allocates nothing.
std::uint64_t checksum(std::span<const std::int32_t> q);

// XXH64 of arbitrary bytes (seed 0); checksum() is this over q's bytes.
std::uint64_t xxh64(std::span<const std::uint8_t> bytes);

// ---------------------------------------------------------------------------
// Topology (goes in StreamInfo.topology)

// Worst-case size of encode_topology's output.
std::size_t topology_bound(std::size_t index_count, std::size_t vertex_count);

// Codes a triangle list with meshoptimizer's index codec (then zstd where that
// is smaller). indices.size() must be a multiple of 3 and at most
// 3 * kMaxTriangleCount, every index below vertex_count, vertex_count at most
// kMaxVertexCount; otherwise returns invalid_argument. out needs
// topology_bound() bytes (invalid_argument if smaller). Returns the number of
// bytes written. Allocates scratch about the size of the output.
Result<std::size_t> encode_topology(std::span<const std::uint32_t> indices,
                                    std::uint32_t vertex_count, std::span<std::uint8_t> out);

struct TopologyInfo {
  std::uint32_t vertex_count = 0;
  std::uint32_t triangle_count = 0;
};

// Reads the header of a coded topology: version and counts, each checked
// against the limits. Returns a parse error for anything else. Allocates nothing.
Result<TopologyInfo> read_topology_info(std::span<const std::uint8_t> data);

// Decodes a coded topology into indices, whose size must be 3 * triangle_count
// of read_topology_info(data) (invalid_argument otherwise). Triangle order and
// winding are kept; the index codec may rotate the corners of a triangle. Returns a parse
// error for malformed data, trailing bytes, or an index that is not below the
// vertex count. Allocates scratch at most the declared size of the inner
// stream, which is checked against a bound first.
Status decode_topology(std::span<const std::uint8_t> data, std::span<std::uint32_t> indices);

// ---------------------------------------------------------------------------
// Deformation basis (goes in StreamInfo.codec.basis)
//
// Prediction from the basis: with anchor a, fields f_k and per-frame integer
// coefficients c_k, the predicted grid coordinate of value i is
//   (a[i] * 2^16 + sum_k c_k * f_k[i] + 2^(F+15)) >> (F + 16)
// in int64 arithmetic, where a and f_k are int32 in units of step / 2^F
// (F = fraction_bits). Integer arithmetic makes the prediction identical on
// every platform; the residual to the true grid coordinate travels exactly.

class Basis {
 public:
  std::uint32_t vertex_count() const { return vertex_count_; }
  std::uint32_t field_count() const { return static_cast<std::uint32_t>(fields_.size()); }
  std::uint32_t fraction_bits() const { return fraction_bits_; }
  // 3 * vertex_count values each.
  std::span<const std::int32_t> anchor() const { return anchor_; }
  std::span<const std::int32_t> field(std::size_t k) const { return fields_.at(k); }

 private:
  friend Result<Basis> make_basis(const Grid&, std::span<const float>,
                                  std::span<const std::span<const float>>);
  friend Result<Basis> decode_basis(std::span<const std::uint8_t>, std::uint32_t);
  std::uint32_t vertex_count_ = 0;
  std::uint32_t fraction_bits_ = 0;
  HugePageVector<std::int32_t> anchor_;
  std::vector<HugePageVector<std::int32_t>> fields_;
};

// The largest field value a basis may hold (keeps the int64 sums exact).
inline constexpr std::int32_t kMaxFieldValue = 1 << 24;

// Builds a basis from float data: anchor_mm (the rest shape, xyz per vertex)
// and 1..kMaxBasisFields displacement fields (mm per unit of some scalar,
// same size as the anchor). Positions the stream will send should be close to
// anchor + sum_k s_k * field_k for some scalars s_k; the better they are, the
// smaller the frames. Returns invalid_argument for empty, mismatched,
// non-finite or too large input or an invalid grid. Allocates 3 * 4 bytes per
// vertex per array.
Result<Basis> make_basis(const Grid& grid, std::span<const float> anchor_mm,
                         std::span<const std::span<const float>> fields_mm);

// Worst-case size of encode_basis's output.
std::size_t basis_bound(std::uint32_t vertex_count, std::uint32_t field_count);

// Codes a basis (meshoptimizer vertex codec and zstd). out needs basis_bound()
// bytes (invalid_argument if smaller). Returns the number of bytes written.
// Allocates scratch of about basis_bound() bytes.
Result<std::size_t> encode_basis(const Basis& basis, std::span<std::uint8_t> out);

// Decodes a coded basis whose vertex count must equal expected_vertex_count
// (at most kMaxVertexCount). Returns a parse error for anything malformed,
// another vertex count, more than kMaxBasisFields fields, a field value beyond
// kMaxFieldValue, more than kMaxBasisExpansion times its bytes decoded, or
// trailing bytes. Allocates the basis (12 bytes per vertex per array) only
// after the header checks.
Result<Basis> decode_basis(std::span<const std::uint8_t> data, std::uint32_t expected_vertex_count);

// ---------------------------------------------------------------------------
// Frame payloads (go in Frame.payload)
//
// Layout: version u8 | prediction u8 | vertex_count u32 | per prediction:
//   none:     positions section (meshoptimizer vertex codec over int32 xyz)
//   basis:    field_count u8 | field_count x coefficient i32 | residual section
//   previous: residual section (residual to the reference frame)
// All integers little-endian. See docs/codec.md for the sections.

enum class Prediction : std::uint8_t {
  none = 0,      // intra: the positions alone
  basis = 1,     // from the stream's basis and this frame's coefficients
  previous = 2,  // from an earlier reconstructed frame (the reference)
};

struct FrameInfo {
  Prediction prediction = Prediction::none;
  std::uint32_t vertex_count = 0;
  // A frame that needs no earlier frame can be a keyframe.
  bool needs_reference() const { return prediction == Prediction::previous; }
};

// Reads a payload's header: version, prediction and vertex count (checked
// against kMaxVertexCount). Returns a parse error otherwise. Allocates nothing.
Result<FrameInfo> read_frame_info(std::span<const std::uint8_t> payload);

// Worst-case size of one encoded frame payload.
std::size_t frame_bound(std::uint32_t vertex_count, std::uint32_t field_count);

// Encodes frames of one stream. Not thread-safe; one per encoding thread.
class FrameEncoder {
 public:
  // basis may be null (no basis prediction); when not, it must outlive the
  // encoder and have vertex_count vertices. Throws std::invalid_argument when
  // vertex_count is 0 or above kMaxVertexCount or the basis does not match.
  FrameEncoder(std::uint32_t vertex_count, const Basis* basis);
  ~FrameEncoder();
  FrameEncoder(FrameEncoder&&) noexcept;
  FrameEncoder& operator=(FrameEncoder&&) noexcept;

  // A frame that needs no reference: intra coded, or from the basis when that
  // is smaller. q holds 3 * vertex_count grid coordinates; out needs
  // frame_bound() bytes. Returns the bytes written, or invalid_argument for
  // wrong sizes. Allocates scratch on first use and keeps it. checksum, when
  // not null, receives checksum(q), taken in the encoder's own pass over q
  // where it makes one (from a basis, or against a reference).
  Result<std::size_t> encode_keyframe(std::span<const std::int32_t> q, std::span<std::uint8_t> out,
                                      std::uint64_t* checksum = nullptr);

  // A frame that may use reference (the reconstructed frame it is predicted
  // from, 3 * vertex_count values; for this codec that is the reference's q)
  // or the basis, whichever codes smaller. Same contract as encode_keyframe.
  Result<std::size_t> encode_predicted(std::span<const std::int32_t> q,
                                       std::span<const std::int32_t> reference,
                                       std::span<std::uint8_t> out,
                                       std::uint64_t* checksum = nullptr);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Decodes frames of one stream. Not thread-safe; one per decoding thread.
class FrameDecoder {
 public:
  // Same requirements as FrameEncoder's constructor.
  FrameDecoder(std::uint32_t vertex_count, const Basis* basis);
  ~FrameDecoder();
  FrameDecoder(FrameDecoder&&) noexcept;
  FrameDecoder& operator=(FrameDecoder&&) noexcept;

  // Decodes payload into out (3 * vertex_count values; invalid_argument
  // otherwise). reference is the reconstructed frame the payload is predicted
  // from; it must hold 3 * vertex_count values when
  // read_frame_info(payload)->needs_reference(), and is ignored otherwise (it
  // may alias out). Returns a parse error for a payload that is truncated,
  // has trailing bytes, another version or vertex count, needs a basis the
  // stream lacks, or reconstructs a coordinate outside int32; out is then
  // unspecified. Allocates scratch bounded by the vertex count, kept for reuse.
  // checksum, when not null, receives checksum(out) on success, taken block
  // by block as the values are reconstructed (no pass of its own).
  Status decode(std::span<const std::uint8_t> payload, std::span<const std::int32_t> reference,
                std::span<std::int32_t> out, std::uint64_t* checksum = nullptr);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// ---------------------------------------------------------------------------
// Streams: one stream's frames in order, on plain structs. The wire glue
// (lungstream/proto/stream_codec.h) fills these from and into the StreamInfo
// and Frame messages.

// A decoder's own maxima for a stream description (a client's memory), below
// the codec's limits; a description beyond them is refused before anything
// is allocated for it.
struct DescriptionLimits {
  std::uint32_t max_vertices = kMaxVertexCount;
  std::uint32_t max_triangles = kMaxTriangleCount;
};

// What a stream description holds for the codec. topology is
// encode_topology's output, basis encode_basis's (empty for a stream without
// a basis); both are caller-owned and read only while a StreamDecoder is
// created.
struct StreamParams {
  std::uint32_t format_version = kFormatVersion;
  std::uint32_t vertex_count = 0;
  std::uint32_t triangle_count = 0;
  Grid grid;
  std::span<const std::uint8_t> topology;
  std::span<const std::uint8_t> basis;
  DescriptionLimits limits;
};

enum class FrameKind : std::uint8_t {
  keyframe,   // decodes from the stream description alone
  predicted,  // may need the reconstruction of an earlier frame
};

// What travels beside a frame payload.
struct FrameHeader {
  std::uint64_t seq = 0;
  FrameKind kind = FrameKind::keyframe;
  std::uint64_t predicted_from = 0;  // seq itself when the payload needs no reference
  std::uint64_t checksum = 0;        // checksum() of the reconstructed positions
};

// Everything a client needs to decode a stream's frames, validated.
class StreamDecoder {
 public:
  // Checks the parameters (format version, vertex and triangle counts against
  // the limits, the caller's maxima and the topology's header, every vertex
  // used by a triangle, the grid) before it allocates, then decodes topology
  // and basis (decode_basis: kMaxBasisExpansion). Returns a parse error
  // naming the first problem. Allocates the indices and the basis.
  static Result<StreamDecoder> create(const StreamParams& params);

  std::uint32_t vertex_count() const { return vertex_count_; }
  const Grid& grid() const { return grid_; }
  std::span<const std::uint32_t> indices() const { return indices_; }
  // Moves the indices out, for a caller that keeps them (frames decode
  // without them); indices() is empty afterwards. Saves a copy of 12 bytes a
  // triangle, and its page faults, at a client's join.
  std::vector<std::uint32_t> take_indices() { return std::move(indices_); }
  const Basis* basis() const { return basis_.get(); }

  struct Decoded {
    std::uint64_t checksum = 0;     // of the reconstructed positions
    bool checksum_matches = false;  // equal to the header's checksum
  };

  // Checks the header against the payload (a keyframe's payload needs no
  // reference; predicted_from is earlier than seq when the payload needs a
  // reference, and seq itself otherwise) and decodes the payload into out,
  // as FrameDecoder::decode. reference is the reconstructed frame whose seq
  // is header.predicted_from. Returns a parse or invalid_argument error for a
  // malformed frame; a frame that decodes but whose checksum differs is not
  // an error: checksum_matches is false and the client should not show it.
  Result<Decoded> decode(const FrameHeader& header, std::span<const std::uint8_t> payload,
                         std::span<const std::int32_t> reference, std::span<std::int32_t> out);

 private:
  StreamDecoder() = default;
  std::uint32_t vertex_count_ = 0;
  Grid grid_;
  std::vector<std::uint32_t> indices_;
  std::unique_ptr<Basis> basis_;  // stable address for decoder_
  std::unique_ptr<FrameDecoder> decoder_;
};

// Encodes the frames of one stream with their headers.
class StreamEncoder {
 public:
  // Requirements of FrameEncoder; the basis must outlive the encoder.
  StreamEncoder(std::uint32_t vertex_count, const Basis* basis);

  struct Encoded {
    FrameHeader header;
    std::size_t payload_size = 0;  // bytes written to out
  };

  // Encodes frame seq into out, which needs frame_bound() bytes: a keyframe
  // when reference is empty, else predicted from the frame reference_seq
  // (< seq) whose reconstruction is reference. Returns the header and the
  // payload size, or invalid_argument for wrong sizes or seqs. Allocates as
  // FrameEncoder.
  Result<Encoded> encode(std::uint64_t seq, std::span<const std::int32_t> q,
                         std::span<const std::int32_t> reference, std::uint64_t reference_seq,
                         std::span<std::uint8_t> out);

 private:
  FrameEncoder encoder_;
};

}  // namespace lungstream::codec
