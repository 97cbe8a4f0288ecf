// The connection state of a client (waiting, following, stale, restarted,
// lost) from what the worker sees: streams adopted, frames verified, the
// server's writers leaving, and time passing. No DDS and no threads here, so
// the rules are tested on their own with a made-up clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include "lungstream/sdk/client.h"

namespace lungstream::sdk {

class Connection {
 public:
  using Clock = std::chrono::steady_clock;

  Connection(std::chrono::milliseconds stale_after, std::chrono::milliseconds lost_after)
      : stale_after_(stale_after), lost_after_(lost_after) {}

  // Each returns the change of state it causes, if any.
  // A stream adopted: the first (generation 1) or a new server run.
  std::optional<StateEvent> adopted(std::uint64_t generation, Clock::time_point now);
  std::optional<StateEvent> frame_verified(Clock::time_point now);
  // The followed server's writers are no longer matched.
  std::optional<StateEvent> server_gone();
  // Stale and lost by the passing of time.
  std::optional<StateEvent> tick(Clock::time_point now);
  // Whether a writer other than the followed server claims the stream id.
  std::optional<StateEvent> set_contested(bool contested);
  bool contested() const { return contested_; }

  ConnectionState state() const { return state_; }
  // Whether another server may take over the stream id: the followed
  // server's writers left (server_gone) and it has not verified a frame
  // since. Time alone is never enough: a live server that pauses, however
  // long, keeps its stream.
  bool may_be_replaced() const { return server_gone_; }
  std::uint64_t stale_periods() const { return stale_periods_; }

 private:
  std::optional<StateEvent> become(ConnectionState next, const char* reason);

  std::chrono::milliseconds stale_after_, lost_after_;
  ConnectionState state_ = ConnectionState::waiting;
  std::uint64_t generation_ = 0;
  Clock::time_point last_progress_{};  // the newest verified frame, or the adoption
  bool server_gone_ = false;
  bool contested_ = false;
  std::uint64_t stale_periods_ = 0;
};

}  // namespace lungstream::sdk
