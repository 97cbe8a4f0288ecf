#include "scheduler.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lungstream::server {

FrameScheduler::FrameScheduler(TimePoint start, double rate_hz) : start_(start), rate_hz_(rate_hz) {
  if (!(std::isfinite(rate_hz) && rate_hz > 0))
    throw std::invalid_argument("FrameScheduler: the rate must be positive");
}

std::chrono::nanoseconds FrameScheduler::since_start(std::uint64_t k) const {
  // k * 1e9 / rate in double is exact to well under a nanosecond for any run
  // shorter than years; each slot is computed from the start, never summed.
  const double ns = static_cast<double>(k) * 1e9 / rate_hz_;
  return std::chrono::nanoseconds(std::llround(ns));
}

std::uint64_t FrameScheduler::advance(TimePoint now) {
  std::uint64_t next = slot_ + 1;
  if (due(next) < now) {
    // Jump straight to the first slot at or after `now` (a long stall costs
    // O(1), not one step per missed slot), then correct for rounding.
    const double elapsed_s = std::chrono::duration<double>(now - start_).count();
    next = std::max(next, static_cast<std::uint64_t>(std::ceil(elapsed_s * rate_hz_)));
    while (next > slot_ + 1 && due(next - 1) >= now) --next;
    while (due(next) < now) ++next;
  }
  const std::uint64_t skipped = next - slot_ - 1;
  skipped_ += skipped;
  slot_ = next;
  return skipped;
}

}  // namespace lungstream::server
