#include "readiness.h"

namespace lungstream::server {

void Readiness::frame_published(Clock::time_point at) {
  last_frame_.store(at.time_since_epoch().count(), std::memory_order_relaxed);
}

std::string Readiness::not_ready_reason(Clock::time_point now) const {
  const Clock::rep last = last_frame_.load(std::memory_order_relaxed);
  if (last == 0) return "no frame published yet";
  const auto age = now - Clock::time_point(Clock::duration(last));
  if (age <= kMaxFrameAge) return {};
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(age).count();
  return "no frame published for " + std::to_string(ms) + " ms";
}

}  // namespace lungstream::server
