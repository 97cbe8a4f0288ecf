// The check every breath sample passes before it drives the lung, whatever
// its source (a replayed file or a sensor on DDS): finite values, flow or
// volume (pressure alone cannot drive the lung), each within the bounds the trace reader
// keeps (pv::BreathTraceLimits: beyond any patient), and
// a time later than the last accepted sample's. A rejected sample changes
// nothing; its reason is counted.
//
// Contract: not thread-safe (one checker per source, on that source's thread).
// Allocates nothing.
#pragma once

#include <cstdint>
#include <optional>

#include "lungstream/pv/breath_trace.h"

namespace lungstream::server {

enum class SampleVerdict { accepted, not_finite, out_of_range, empty, backwards, duplicate };

struct SampleRejections {
  std::uint64_t not_finite = 0, out_of_range = 0, empty = 0, backwards = 0, duplicate = 0;
  std::uint64_t total() const { return not_finite + out_of_range + empty + backwards + duplicate; }
};

class SampleCheck {
 public:
  // Judges one sample; an accepted one becomes the last time later ones
  // must pass.
  SampleVerdict check(const pv::BreathSample& sample);
  const SampleRejections& rejections() const { return rejections_; }
  // Forgets the last time (a replay that starts over).
  void restart() { last_time_s_.reset(); }

 private:
  SampleVerdict judge(const pv::BreathSample& sample) const;
  const pv::BreathTraceLimits limits_;
  std::optional<double> last_time_s_;
  SampleRejections rejections_;
};

}  // namespace lungstream::server
