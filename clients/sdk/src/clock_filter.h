// The estimate of a server's clock from four-timestamp exchanges (NTP's
// clock filter, as WiVRn's clock offset estimator uses it): a window of the
// latest exchanges, of which only the lowest-delay ones count, since queueing
// only ever adds delay; drift by a least-squares line through them; and a
// jump of the client's clock (several exchanges in a row far off the line,
// agreeing with each other) restarts the window.
//
// Contract: pure maths on the caller's timestamps (no clock, no thread);
// not thread-safe. Any int64 times are accepted: the caller refuses absurd
// exchanges before add().
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

namespace lungstream::sdk {

// One exchange: t1 and t4 on the client's clock (request sent, reply
// received), t2 and t3 on the server's (request received, reply sent).
struct TimeExchange {
  std::int64_t t1 = 0, t2 = 0, t3 = 0, t4 = 0;
};

struct FilterEstimate {
  bool valid = false;              // at least kValidAfter exchanges in the window
  std::int64_t offset_ns = 0;      // server minus client at reference_client_ns
  double drift_ppm = 0;            // d(offset)/d(client time), in ppm
  std::int64_t round_trip_ns = 0;  // the window's lowest delay
  std::int64_t uncertainty_ns = 0;
  std::int64_t reference_client_ns = 0;  // the newest exchange's midpoint
  std::size_t samples = 0;               // exchanges in the window
};

class ClockFilter {
 public:
  static constexpr std::size_t kWindow = 32;  // at 1 Hz, 32 s of exchanges
  static constexpr std::size_t kBest = 8;     // the lowest-delay quarter counts
  static constexpr std::size_t kValidAfter = 4;
  static constexpr std::size_t kJumpExchanges = 3;  // in a row, agreeing
  // Drift is fitted only over best samples this far apart: over less, the
  // delays' jitter would dominate the slope.
  static constexpr std::int64_t kMinDriftSpanNs = 4'000'000'000;
  // A sample counts as off the line beyond this, plus its own half round trip.
  static constexpr std::int64_t kMinJumpNs = 2'000'000;
  static constexpr double kMaxDriftPpm = 1000;  // beyond any crystal: jitter

  // Adds one exchange. Returns true when it completed a jump of the client's
  // clock: the window then restarts from the exchanges after the jump.
  bool add(const TimeExchange& exchange);
  const FilterEstimate& estimate() const { return estimate_; }
  std::uint64_t jumps() const { return jumps_; }

 private:
  struct Sample {
    std::int64_t offset_ns, delay_ns, mid_ns;
  };
  static Sample sample_of(const TimeExchange& x);
  bool off_the_line(const Sample& s) const;
  bool suspects_agree() const;
  void refit();

  std::deque<Sample> window_;
  std::vector<Sample> suspects_;  // consecutive samples off the line
  FilterEstimate estimate_;
  std::uint64_t jumps_ = 0;
};

}  // namespace lungstream::sdk
