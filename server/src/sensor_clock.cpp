#include "sensor_clock.h"

#include <algorithm>
#include <cmath>

namespace lungstream::server {

std::int64_t SensorClock::map(double sensor_time_s, std::int64_t arrival_ns) {
  const auto sensor_ns = static_cast<std::int64_t>(std::llround(sensor_time_s * 1e9));
  const std::int64_t offset = arrival_ns - sensor_ns;
  offset_ns_ = offset_ns_ ? std::min(*offset_ns_, offset) : offset;
  std::int64_t mapped = sensor_ns + *offset_ns_;
  // Strictly later than the last: the tracker refuses a repeated time.
  if (last_mapped_ns_) mapped = std::max(mapped, *last_mapped_ns_ + 1);
  last_mapped_ns_ = mapped;
  return mapped;
}

}  // namespace lungstream::server
