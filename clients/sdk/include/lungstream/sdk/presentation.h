// lungstream::sdk, presentation: the mesh as it depicts a display time, into
// buffers the application owns (Client::sample in client.h). Self-contained
// and C++17.
//
// A display time (the client's clock, e.g. OpenXR's predictedDisplayTime) is
// mapped to the server's clock and the playout delay is subtracted: that is
// the stream time shown. The SDK keeps the last few frames of the followed
// stream generation and interpolates between the two whose depicts_time_ns
// bracket it, extrapolates by at most one frame interval when the next frame
// is late, and otherwise holds the nearest frame. Every headset runs the same
// rule, so headsets with the same delay show the same stream time at the
// same true instant.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "lungstream/sdk/lungstream_sdk.h"
#include "lungstream/sdk/registration.h"
#include "lungstream/sdk/result.h"
#include "lungstream/sdk/stream.h"

namespace lungstream::sdk {

// The coordinates written. The stream's own: DICOM LPS in millimetres (+x
// the patient's left, +y posterior, +z superior). OpenXR: metres,
// right-handed, +Y up: X = left, Y = superior, Z = anterior (x, z, -y), so
// the patient faces +Z and a viewer looking along -Z sees the patient's left
// on their right. Unity: metres, left-handed, +Y up, +Z forward: X = left,
// Y = superior, Z = posterior (x, z, y), the same placement as OpenXR seen
// through Unity's flipped Z; a mirror, so triangles are wound the other way
// (triangle_indices gives them so).
//
// With a registration (SampleTarget::model_to_world) the vertices are placed
// in the world instead: the registration's world is right-handed and in mm
// (the tracker's space, e.g. the OpenXR reference space the fiducials were
// measured in); stream_lps_mm writes it as it is, OpenXR in metres, Unity in
// metres with Z flipped (Unity's view of a right-handed space), wound the
// other way as above.
enum class VertexConvention { stream_lps_mm = 0, openxr = 1, unity = 2 };

enum class SampleMode {
  interpolated = 0,  // between the two frames around the stream time
  extrapolated = 1,  // past the newest frame, by at most one frame interval
  held = 2,          // the nearest frame as it is (a single frame, a gap, or before the oldest)
};
LUNGSTREAM_SDK_API const char* to_string(SampleMode mode);

struct PresentationOptions {
  // The playout delay in milliseconds; 0: adaptive (a high percentile of how
  // late frames arrive after the instant they depict, plus a margin, in
  // 5 ms steps, raised at once and lowered slowly).
  double target_delay_ms = 0;
};

// Where sample() writes: buffers the caller owns, sizes in floats.
struct SampleTarget {
  float* positions = nullptr;  // 3 floats a vertex
  std::size_t position_capacity = 0;
  float* normals = nullptr;  // optional: unit area-weighted vertex normals, 3 a vertex
  std::size_t normal_capacity = 0;
  VertexConvention convention = VertexConvention::stream_lps_mm;
  // Optional: model to world (e.g. RegistrationTracker::model_to_world at the
  // display time); read during the call only. Its rotation must be proper and
  // its scale positive.
  const RigidTransform* model_to_world = nullptr;
};

struct SampleResult {
  SampleMode mode = SampleMode::held;
  // interpolated: 0..1 from seq_before to seq_after; extrapolated: > 1.
  double fraction = 0;
  std::int64_t extrapolated_ns = 0;  // past the newest frame (extrapolated only)
  std::int64_t stream_time_ns = 0;   // server clock: the instant shown
  std::int64_t delay_ns = 0;         // the playout delay used
  std::uint64_t seq_before = 0;      // the frames used (equal when held)
  std::uint64_t seq_after = 0;
  std::uint32_t frames_behind = 0;  // frames kept that depict a later instant than shown
  double volume_ml = 0;             // the stream's breathing volume, interpolated the same way
  std::size_t vertex_count = 0;     // written to positions (and normals)
  // The stream the vertices belong to (topology, generation).
  std::shared_ptr<const StreamDescription> stream;
};

struct PresentationStats {
  double delay_ms = 0;  // in use now
  std::uint64_t samples = 0;
  std::uint64_t interpolated = 0;
  std::uint64_t extrapolated = 0;
  std::uint64_t held = 0;
  // Frames that arrived after a display time that needed them had passed.
  std::uint64_t late_frames = 0;
  std::int64_t extrapolated_ns = 0;  // summed over extrapolated samples
  std::uint64_t refused_samples = 0;  // sample() calls that returned an error
};

// The stream's triangles, wound for `convention` (reversed for Unity), into
// out (capacity in indices). Returns the count written; invalid_argument if
// out is null or too small.
LUNGSTREAM_SDK_API Result<std::size_t> triangle_indices(const StreamDescription& stream,
                                                        VertexConvention convention,
                                                        std::uint32_t* out, std::size_t capacity);

}  // namespace lungstream::sdk
