// The frame clock: frame slot k is due at start + k / rate on the steady
// clock, an absolute schedule, so rounding never accumulates into drift.
//
// When a frame finishes after the next slot's due time, the slots that have
// passed are skipped (and counted), never queued: the next frame is the first
// slot still in the future, and the caller sleeps until it. The scheduler
// reads no clock itself (the caller passes `now`), so tests drive it with any
// time points they like.
#pragma once

#include <chrono>
#include <cstdint>

namespace lungstream::server {

class FrameScheduler {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;

  // rate_hz must be positive and finite (throws std::invalid_argument).
  FrameScheduler(TimePoint start, double rate_hz);

  // The slot of the frame to produce next, and when it is due.
  std::uint64_t slot() const { return slot_; }
  TimePoint due() const { return due(slot_); }
  // When slot k is due: start + since_start(k).
  TimePoint due(std::uint64_t k) const { return start_ + since_start(k); }
  // round(k * 1e9 / rate) ns: strictly increasing in k for any rate below 1 GHz.
  std::chrono::nanoseconds since_start(std::uint64_t k) const;
  // Seconds from the start to slot k, exactly k / rate (the breathing clock).
  double time_s(std::uint64_t k) const { return static_cast<double>(k) / rate_hz_; }

  // The frame of slot() finished at `now`: moves to the first later slot whose
  // due time is not before `now`, counting the slots passed over. Returns the
  // number skipped by this call.
  std::uint64_t advance(TimePoint now);

  std::uint64_t skipped() const { return skipped_; }
  double rate_hz() const { return rate_hz_; }
  TimePoint start() const { return start_; }

 private:
  TimePoint start_;
  double rate_hz_;
  std::uint64_t slot_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace lungstream::server
