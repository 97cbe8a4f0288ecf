// The packets the delay relay holds: each gets a release time drawn
// uniformly from [delay - jitter, delay + jitter] after its arrival, and
// leaves when that time comes, so two packets that arrive closer together
// than 2 x jitter may leave in the other order. Counts what it released, how
// many left before a packet that arrived earlier (reordered) and the
// delays it gave.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <queue>
#include <random>
#include <vector>

namespace lungstream::testing {

class HeldPackets {
 public:
  using Clock = std::chrono::steady_clock;

  HeldPackets(std::chrono::microseconds delay, std::chrono::microseconds jitter, std::uint64_t seed)
      : random_(seed),
        delay_us_(static_cast<double>((delay - jitter).count()),
                  static_cast<double>((delay + jitter).count())) {}

  // id: the kernel's packet id, which rises with the arrival order.
  void hold(std::uint32_t id, Clock::time_point arrival) {
    const auto delay = std::chrono::microseconds(static_cast<std::int64_t>(delay_us_(random_)));
    held_.push({arrival + delay, id, delay});
  }

  // When the next held packet is due; nullopt when none is held.
  std::optional<Clock::time_point> next_due() const {
    if (held_.empty()) return std::nullopt;
    return held_.top().due;
  }

  // Calls release(id) for every packet due at `now` (all of them when
  // everything is true), in the order of their release times.
  template <typename Release>
  void release_due(Clock::time_point now, Release&& release, bool everything = false) {
    while (!held_.empty() && (everything || held_.top().due <= now)) {
      const Packet p = held_.top();
      held_.pop();
      if (released_ > 0 && p.id < newest_released_) ++reordered_;
      if (released_ == 0 || p.id > newest_released_) newest_released_ = p.id;
      ++released_;
      total_delay_ += p.delay;
      release(p.id);
    }
  }

  std::uint64_t released() const { return released_; }
  std::uint64_t reordered() const { return reordered_; }
  double mean_delay_ms() const {
    if (released_ == 0) return 0;
    return std::chrono::duration<double, std::milli>(total_delay_).count() /
           static_cast<double>(released_);
  }

 private:
  struct Packet {
    Clock::time_point due;
    std::uint32_t id;
    std::chrono::microseconds delay;
    bool operator>(const Packet& other) const { return due > other.due; }
  };

  std::mt19937_64 random_;
  std::uniform_real_distribution<double> delay_us_;
  std::priority_queue<Packet, std::vector<Packet>, std::greater<>> held_;
  std::uint64_t released_ = 0, reordered_ = 0;
  std::uint32_t newest_released_ = 0;
  std::chrono::microseconds total_delay_{0};
};

}  // namespace lungstream::testing
