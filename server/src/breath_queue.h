// The hand-off from the thread that receives breath samples to the frame
// loop: bounded, the oldest sample dropped (and counted) when it is full, so
// a flood costs the receiver a lock per sample and the frame loop one drain
// per frame, whatever the sender does.
//
// Contract: thread-safe; allocates its capacity at construction.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

#include "breath_sample_check.h"

namespace lungstream::server {

// An accepted sample, its time mapped to the server's clock.
struct TimedSample {
  std::int64_t time_ns = 0;                       // server wall clock of the measurement
  std::chrono::steady_clock::time_point arrived;  // when the server had it
  pv::BreathSample sample;
};

class BreathQueue {
 public:
  explicit BreathQueue(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

  void push(const TimedSample& sample) {
    const std::lock_guard lock(mutex_);
    if (samples_.size() == capacity_) {
      samples_.pop_front();
      ++dropped_;
    }
    samples_.push_back(sample);
  }
  // Moves everything queued into out (cleared first), oldest first.
  void drain(std::vector<TimedSample>& out) {
    out.clear();
    const std::lock_guard lock(mutex_);
    out.assign(samples_.begin(), samples_.end());
    samples_.clear();
  }
  std::uint64_t dropped() const {
    const std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::deque<TimedSample> samples_;
  std::uint64_t dropped_ = 0;
};

}  // namespace lungstream::server
