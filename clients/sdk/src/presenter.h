// Client::sample's engine, apart from DDS: keeps the followed generation's
// last frames (FrameHistory), the playout delay (PlayoutDelay) and the
// counters, and writes the mesh at a stream time into the caller's buffers.
// Times here are on the server's clock; the Client maps display times.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>

#include "frame_history.h"
#include "lungstream/sdk/presentation.h"
#include "frame_normals.h"
#include "playout_delay.h"
#include "vertex_transform.h"

namespace lungstream::sdk {

class Presenter {
 public:
  explicit Presenter(const PresentationOptions& options);

  // A verified frame, in seq order, ready at arrival_ns (server clock).
  void add(std::shared_ptr<const Frame> frame, std::int64_t arrival_ns);

  // The mesh at display_ns (server clock) minus the playout delay. Errors:
  // no_data before the first frame; invalid_argument for a null or too
  // small buffer (nothing written). Safe from any thread.
  Result<SampleResult> sample(std::int64_t display_ns, const SampleTarget& target);

  PresentationStats stats() const;

 private:
  struct Choice;
  Choice choose(std::int64_t stream_time_ns, std::int64_t delay_ns);
  void write_normals(const Choice& choice, const SampleTarget& target, const VertexTransform& transform);

  mutable std::mutex mutex_;  // everything but the normals
  FrameHistory history_;
  PlayoutDelay delay_;
  PresentationStats stats_;
  // The latest stream time a sample asked for: a frame depicting later than
  // the newest kept, arriving once a sample has asked past that newest, is late.
  std::int64_t latest_wanted_ns_ = std::numeric_limits<std::int64_t>::min();

  FrameNormals normals_;
};

}  // namespace lungstream::sdk
