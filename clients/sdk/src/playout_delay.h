// The playout delay: how far behind the server's clock the stream time shown
// runs, so the frame after it has usually arrived. Fixed, or adaptive by a
// rule every headset runs alike: the 99th percentile of how late frames
// arrive (arrival on the server's clock, after decoding, minus the instant
// they depict) over the last kWindow frames, plus one frame interval (the
// next frame must be there, not only the current one) and kMarginNs,
// rounded up to kStepNs, at most kMaxNs (what the frame history spans). It
// rises at once and falls only after kFallAfter frames in a row asked for
// less, to the most any of them asked, so it does not wobble.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lungstream::sdk {

class PlayoutDelay {
 public:
  static constexpr std::size_t kWindow = 128;
  static constexpr std::int64_t kMarginNs = 2'000'000;
  static constexpr std::int64_t kStepNs = 5'000'000;
  static constexpr std::size_t kFallAfter = 120;
  static constexpr std::int64_t kMaxNs = 150'000'000;
  static constexpr std::int64_t kInitialNs = 50'000'000;  // adaptive, before any frame
  // A frame later than this is an old one (the keyframe a late joiner gets
  // at once), not jitter: not counted.
  static constexpr std::int64_t kMaxLatenessNs = 1'000'000'000;

  // fixed_ns > 0: that delay always; 0: adaptive.
  explicit PlayoutDelay(std::int64_t fixed_ns);

  // A frame that depicts `interval_ns` after the one before it arrived
  // `lateness_ns` after the instant it depicts.
  void observe(std::int64_t lateness_ns, std::int64_t interval_ns);
  std::int64_t delay_ns() const { return delay_ns_; }
  bool adaptive() const { return fixed_ns_ == 0; }

 private:
  std::int64_t wanted_ns() const;

  std::int64_t fixed_ns_;
  std::int64_t delay_ns_;
  std::vector<std::int64_t> lateness_;  // ring of the last kWindow
  std::size_t next_ = 0;
  std::int64_t interval_ns_ = 0;
  std::size_t asked_less_ = 0;
  std::int64_t most_asked_ns_ = 0;  // over the frames that asked less in a row
  bool seen_ = false;
};

}  // namespace lungstream::sdk
