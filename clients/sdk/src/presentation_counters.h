// What the presenter (sample() and its playout delay) reports in each
// ClientStatus: it stores, the status publisher on the worker loads.
#pragma once

#include <atomic>
#include <cstdint>

namespace lungstream::sdk {

struct PresentationCounters {
  // The playout delay in use: server timestamp to display.
  std::atomic<double> presentation_delay_ms{0};
  // Display times for which the frame after them had not arrived.
  std::atomic<std::uint64_t> late_frames{0};
};

}  // namespace lungstream::sdk
