// Whether the server serves its stream now, for /readyz: the frame loop marks
// each published frame, the metrics endpoint's thread asks. The endpoint is
// started only after the mesh is loaded and the writers are created, so a
// recent frame is all that is left to check.
//
// Contract: thread-safe (one atomic); no allocation but the reason's text.
#pragma once

#include <atomic>
#include <chrono>
#include <string>

namespace lungstream::server {

class Readiness {
 public:
  using Clock = std::chrono::steady_clock;

  // A frame older than this means the loop is stuck or the writer fails.
  static constexpr std::chrono::milliseconds kMaxFrameAge{1000};

  void frame_published(Clock::time_point at);
  // Empty when ready, else why not, in one line.
  std::string not_ready_reason(Clock::time_point now) const;

 private:
  std::atomic<Clock::rep> last_frame_{0};  // ticks since the clock's epoch; 0: none yet
};

}  // namespace lungstream::server
