// The one place that decides which frames are keyframes: the first frame,
// one every interval (counted in frame slots from the last keyframe that was
// published, so skipped slots bring the next one earlier, never later), a
// client's request (any number between two frames give one keyframe), a
// change of the stream (the breathing), and the frame after one that did not
// reach DDS (the clients cannot hold its reference).
//
// Contract: pure bookkeeping, no clock, no allocation. Not thread-safe (the
// frame loop owns it).
#pragma once

#include <cstdint>
#include <optional>

namespace lungstream::server {

class KeyframePolicy {
 public:
  enum class Reason {
    none,       // a predicted frame
    first,      // no keyframe has been published yet
    scheduled,  // the interval has passed
    requested,  // a client asked
    forced,     // the breathing changed, or a frame was lost before DDS had it
  };

  // interval_frames >= 1 (0 counts as 1).
  explicit KeyframePolicy(std::uint32_t interval_frames);

  void request() { requested_ = true; }
  void force() { forced_ = true; }

  // The decision for the frame of `slot`; takes the pending request and the
  // forced flag (a lost frame calls failed(), which forces the next one).
  Reason decide(std::uint64_t slot);
  // The frame of `slot`, decided as `reason`, reached DDS.
  void published(std::uint64_t slot, Reason reason);
  // A frame did not reach DDS: the next frame must not need it.
  void failed() { forced_ = true; }

 private:
  std::uint32_t interval_;
  std::optional<std::uint64_t> last_keyframe_slot_;
  bool requested_ = false, forced_ = false;
};

// A keyframe outside the schedule (what the forced_keyframes counter counts).
inline bool outside_schedule(KeyframePolicy::Reason reason) {
  return reason == KeyframePolicy::Reason::requested || reason == KeyframePolicy::Reason::forced;
}
inline bool is_keyframe(KeyframePolicy::Reason reason) {
  return reason != KeyframePolicy::Reason::none;
}

}  // namespace lungstream::server
