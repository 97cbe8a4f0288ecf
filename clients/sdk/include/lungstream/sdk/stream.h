// What a lungstream stream is and what a frame of it holds: the SDK's own
// types, with no DDS, protobuf or codec type behind them. Self-contained and
// C++17. Lengths are millimetres in the model's frame (DICOM LPS: +x left,
// +y posterior, +z superior); times are nanoseconds.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lungstream::sdk {

enum class BreathingPhase { unknown = 0, inhalation = 1, exhalation = 2 };

// Positions lie on origin_mm + k * step_mm; a position is within step/2 of
// the server's per axis.
struct Grid {
  std::array<double, 3> origin_mm{0.0, 0.0, 0.0};
  double step_mm = 0.0;
};

// A named landmark of the model, for registration to the patient.
struct Fiducial {
  std::string name;
  std::array<double, 3> position_mm{0.0, 0.0, 0.0};
};

// The breathing the server runs (its PV driver's parameters).
struct Breathing {
  double breaths_per_min = 0.0;
  double ie_ratio = 0.0;  // inhalation time over exhalation time
  double functional_residual_capacity_ml = 0.0;
  double tidal_volume_ml = 0.0;
  std::string preset;  // empty when set parameter by parameter
};

// A stream as its server describes it, without the mesh: what discovery
// lists.
struct StreamSummary {
  std::string stream_id;
  std::uint32_t vertex_count = 0;
  std::uint32_t triangle_count = 0;
  double frame_rate_hz = 0.0;
  Grid grid;
  std::vector<Fiducial> fiducials;
  Breathing breathing;
  // Which server run publishes the stream: its start time (server clock,
  // since the Unix epoch) and its DDS participant (32 hex digits). Two
  // servers that claim one stream id differ in server_id.
  std::int64_t stream_start_time_ns = 0;
  std::string server_id;
};

// The stream a client follows: the summary and the triangle list.
struct StreamDescription : StreamSummary {
  std::vector<std::uint32_t> indices;  // triangle list, winding as in the source mesh
  // 1 for the first stream a client adopts, +1 for each server run after it.
  std::uint64_t generation = 0;
};

// One reconstructed, verified frame. Immutable once handed out.
struct Frame {
  std::uint64_t seq = 0;         // from 1 per server run
  std::uint64_t generation = 0;  // equals stream->generation
  std::int64_t depicts_time_ns = 0;    // server clock: the breathing instant it shows
  std::int64_t published_time_ns = 0;  // server clock: when it was published
  std::int64_t decoded_time_ns = 0;    // this machine's CLOCK_REALTIME: when it was ready
  BreathingPhase phase = BreathingPhase::unknown;
  double phase_fraction = 0.0;  // 0..1 through the phase
  double volume_ml = 0.0;
  double pressure_cmh2o = 0.0;
  bool keyframe = false;
  std::uint64_t checksum = 0;       // verified against the server's
  std::size_t payload_bytes = 0;    // coded size of this frame
  std::vector<float> positions_mm;  // 3 per vertex, x y z, on stream->grid
  // The stream this frame belongs to: its topology always matches positions_mm.
  std::shared_ptr<const StreamDescription> stream;
  // A writer other than the followed server published a StreamInfo of this
  // stream id and was still matched when the frame was delivered (a second
  // server, or an impostor; Stats::rival_stream_infos counts them).
  bool contested = false;
};

}  // namespace lungstream::sdk
