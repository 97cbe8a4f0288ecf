#include "server_clock.h"

#include <chrono>
#include <cmath>
#include <utility>

namespace lungstream::sdk {
namespace {

std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

ServerClock::ServerClock(ClientClock client_clock)
    : client_clock_(client_clock ? std::move(client_clock) : ClientClock(realtime_ns)) {}

std::int64_t ServerClock::client_now_ns() const { return client_clock_(); }

// Drift is applied to the distance from the reference instant only, so the
// doubles stay small (an epoch in ns does not fit a double's mantissa).
std::int64_t ServerClock::to_server_ns(std::int64_t client_ns) const {
  const std::lock_guard lock(mutex_);
  const double since = static_cast<double>(client_ns - reference_client_ns_);
  return client_ns + estimate_.offset_ns +
         static_cast<std::int64_t>(std::llround(since * estimate_.drift_ppm * 1e-6));
}

std::int64_t ServerClock::to_client_ns(std::int64_t server_ns) const {
  const std::lock_guard lock(mutex_);
  // server = client + offset + d * (client - ref), solved for client.
  const double d = estimate_.drift_ppm * 1e-6;
  const double since = static_cast<double>(server_ns - estimate_.offset_ns - reference_client_ns_);
  return reference_client_ns_ + static_cast<std::int64_t>(std::llround(since / (1.0 + d)));
}

ClockEstimate ServerClock::estimate() const {
  const std::lock_guard lock(mutex_);
  return estimate_;
}

void ServerClock::set(const ClockEstimate& estimate, std::int64_t reference_client_ns) {
  const std::lock_guard lock(mutex_);
  estimate_ = estimate;
  reference_client_ns_ = reference_client_ns;
}

}  // namespace lungstream::sdk
