// The last few verified frames of the followed stream generation, oldest
// first, and the two around a stream time. A frame of another generation
// (a server restarted, perhaps with another mesh) replaces them all: a
// sample is never made of two generations.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "lungstream/sdk/stream.h"

namespace lungstream::sdk {

class FrameHistory {
 public:
  // 200 ms at 60 Hz: more than the adaptive delay's ceiling plus an interval.
  static constexpr std::size_t kDefaultCapacity = 12;

  explicit FrameHistory(std::size_t capacity = kDefaultCapacity);

  // Frames come in seq order; one that does not depict a later instant than
  // the newest kept is ignored (returns false).
  bool add(std::shared_ptr<const Frame> frame);

  // The frames a stream time falls between: before.depicts <= t <
  // after.depicts when both are set; only `before` past the newest; only
  // `after` before the oldest. frames_behind counts the kept frames later
  // than t.
  struct Bracket {
    std::shared_ptr<const Frame> before, after;
    std::uint32_t frames_behind = 0;
    // The interval between the newest two frames (0 with one frame): how
    // far the newest may be extrapolated.
    std::int64_t newest_interval_ns = 0;
    std::shared_ptr<const Frame> before_newest;  // the one before the newest
  };
  Bracket bracket(std::int64_t stream_time_ns) const;

  bool empty() const { return frames_.empty(); }
  const std::shared_ptr<const Frame>& newest() const { return frames_.back(); }
  std::size_t size() const { return frames_.size(); }

 private:
  std::size_t capacity_;
  std::vector<std::shared_ptr<const Frame>> frames_;  // by depicts_time_ns, oldest first
};

}  // namespace lungstream::sdk
