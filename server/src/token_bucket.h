// A token bucket: `rate` tokens a second, at most `burst` saved up. The
// control handler keeps one per client and one for the whole stream.
//
// Contract: pure (the caller passes the time); not thread-safe.
#pragma once

#include <algorithm>
#include <chrono>

namespace lungstream::server {

class TokenBucket {
 public:
  using Clock = std::chrono::steady_clock;

  // Starts full.
  TokenBucket(double rate_per_s, double burst, Clock::time_point now)
      : rate_(rate_per_s), burst_(burst), tokens_(burst), last_(now) {}

  // Takes one token if there is one.
  bool take(Clock::time_point now) {
    refill(now);
    if (tokens_ < 1.0) return false;
    tokens_ -= 1.0;
    return true;
  }
  // Whether take() would succeed now, without taking.
  bool ready(Clock::time_point now) {
    refill(now);
    return tokens_ >= 1.0;
  }

 private:
  void refill(Clock::time_point now) {
    if (now > last_) {
      tokens_ = std::min(burst_, tokens_ + rate_ * std::chrono::duration<double>(now - last_).count());
      last_ = now;
    }
  }

  double rate_, burst_, tokens_;
  Clock::time_point last_;
};

}  // namespace lungstream::server
