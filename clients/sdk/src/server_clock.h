// The client's view of the server's clock: the client's own clock
// (ClientOptions::clock) and the newest estimate of the server's relative
// to it. ClockSync writes the estimate on the worker thread; anything may
// read and convert from any thread (a short lock, never the network).
#pragma once

#include <cstdint>
#include <mutex>

#include "lungstream/sdk/client.h"

namespace lungstream::sdk {

class ServerClock {
 public:
  // client_clock empty: CLOCK_REALTIME in ns.
  explicit ServerClock(ClientClock client_clock);

  // Now on the client's clock.
  std::int64_t client_now_ns() const;
  // A client-clock instant on the server's clock, and back: offset plus the
  // drift since the estimate's reference instant (offset 0 before any
  // exchange; a provisional one while the estimate is not yet valid).
  std::int64_t to_server_ns(std::int64_t client_ns) const;
  std::int64_t to_client_ns(std::int64_t server_ns) const;

  ClockEstimate estimate() const;
  // A new estimate whose offset_ns holds at reference_client_ns.
  void set(const ClockEstimate& estimate, std::int64_t reference_client_ns);

 private:
  ClientClock client_clock_;
  mutable std::mutex mutex_;
  ClockEstimate estimate_;
  std::int64_t reference_client_ns_ = 0;
};

}  // namespace lungstream::sdk
