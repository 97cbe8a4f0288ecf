// Maps a sensor's clock to the server's: server time = sensor time + offset,
// the offset being the smallest (arrival - sensor time) seen so far, i.e.
// that of the least delayed sample, so a mapped time is never after the
// sample's arrival. A lower offset found later moves the mapping back; the
// mapped times are kept strictly increasing all the same, so a frame never
// depicts an earlier instant than the one before.
//
// Contract: not thread-safe; allocates nothing. Times are ns on the server's
// wall clock (Frame.depicts_time_ns's clock).
#pragma once

#include <cstdint>
#include <optional>

namespace lungstream::server {

class SensorClock {
 public:
  // The server time of a sample measured at sensor_time_s and received at
  // arrival_ns (sensor times must grow, as SampleCheck ensures).
  std::int64_t map(double sensor_time_s, std::int64_t arrival_ns);
  // The current offset in ns (nullopt before the first sample).
  std::optional<std::int64_t> offset_ns() const { return offset_ns_; }

 private:
  std::optional<std::int64_t> offset_ns_;
  std::optional<std::int64_t> last_mapped_ns_;
};

}  // namespace lungstream::server
