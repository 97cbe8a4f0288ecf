#include "clock_report.h"

#include <fmt/format.h>

namespace lungstream::client {
namespace {

double ms(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }

}  // namespace

std::string clock_line(const sdk::ClockEstimate& clock) {
  if (!clock.valid) return ", clock not estimated yet";
  return fmt::format(", clock offset {:+.3f} ms +/- {:.3f} ms (round trip {:.3f} ms)",
                     ms(clock.offset_ns), ms(clock.uncertainty_ns), ms(clock.round_trip_ns));
}

nlohmann::ordered_json clock_summary(const sdk::ClockEstimate& clock) {
  return {{"valid", clock.valid},
          {"offset_ms", ms(clock.offset_ns)},
          {"drift_ppm", clock.drift_ppm},
          {"round_trip_ms", ms(clock.round_trip_ns)},
          {"uncertainty_ms", ms(clock.uncertainty_ns)},
          {"exchanges", clock.exchanges},
          {"clock_jumps", clock.clock_jumps},
          {"replies_refused", clock.replies_refused}};
}

}  // namespace lungstream::client
