// Where the lung a frame shows comes from: the local model (a mesh at rest or
// breathing) or a live stream through the client SDK. A source writes each
// frame's vertices into the viewer's buffers, re-creating them when the
// topology changes.
#pragma once

#include <cstdint>
#include <optional>

#include "lungstream/mesh/mesh.h"
#include "lungstream/result.h"
#include "mesh_buffers.h"

namespace lungstream::viewer {

// What one frame depicts.
struct DepictedBreath {
  double time_s = 0;     // model time, or the stream time shown (server clock, s since the epoch)
  double volume_ml = 0;  // the mesh's volume the frame stands for
  int phase = -1;        // 0 inhalation, 1 exhalation, -1 at rest or unknown
  // The stream time shown, server clock, ns; none for the local model.
  std::optional<std::int64_t> stream_time_ns;
  bool topology_changed = false;  // the buffers were re-created for this frame
};

class LungSource {
 public:
  virtual ~LungSource() = default;
  // The box the default camera frames.
  virtual mesh::Bounds bounds() const = 0;
  // Blocks until frame `seq` is due (a live stream paces frames in wall-clock
  // time; the local model's are due at once).
  virtual void wait_until_due(int /*seq*/) {}
  // Frame `seq` into `buffers`, as the lung is at `display_ns` (the client's
  // clock, CLOCK_REALTIME ns: the time a display loop such as OpenXR's
  // predicts the frame is seen); without it, as the source paces frames
  // (wait_until_due). Errors: the model's, or a stream gone silent.
  virtual Result<DepictedBreath> sample(int seq, std::optional<std::int64_t> display_ns, MeshBuffers& buffers) = 0;
  // Now on the clock stream_time_ns is on (the server's); none for the local model.
  virtual std::optional<std::int64_t> now_on_stream_clock() const = 0;
};

}  // namespace lungstream::viewer
