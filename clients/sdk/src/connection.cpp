// The rules of the connection state.
#include "connection.h"

namespace lungstream::sdk {

std::optional<StateEvent> Connection::become(ConnectionState next, const char* reason) {
  if (next == state_) return std::nullopt;
  StateEvent event{next, state_, generation_, reason, contested_};
  if (next == ConnectionState::stale) ++stale_periods_;
  state_ = next;
  return event;
}

std::optional<StateEvent> Connection::set_contested(bool contested) {
  if (contested == contested_) return std::nullopt;
  contested_ = contested;
  return StateEvent{state_, state_, generation_,
                    contested ? "another writer claims the stream id"
                              : "no other writer claims the stream id any more",
                    contested};
}

std::optional<StateEvent> Connection::adopted(std::uint64_t generation, Clock::time_point now) {
  const bool first = generation_ == 0;
  generation_ = generation;
  last_progress_ = now;
  server_gone_ = false;
  // The first stream stays "waiting" until its first frame.
  if (first) return std::nullopt;
  return become(ConnectionState::restarted, "a new server run was adopted");
}

std::optional<StateEvent> Connection::frame_verified(Clock::time_point now) {
  last_progress_ = now;
  server_gone_ = false;  // it is back
  return become(ConnectionState::following, "verified frames arrive");
}

std::optional<StateEvent> Connection::server_gone() {
  server_gone_ = true;
  if (state_ == ConnectionState::waiting && generation_ == 0) return std::nullopt;
  return become(ConnectionState::lost, "the server's writers left the domain");
}

std::optional<StateEvent> Connection::tick(Clock::time_point now) {
  if (generation_ == 0 || state_ == ConnectionState::lost) return std::nullopt;
  const auto quiet = now - last_progress_;
  if (quiet >= lost_after_) return become(ConnectionState::lost, "no verified frame for lost_after");
  if (quiet >= stale_after_ && state_ != ConnectionState::waiting &&
      state_ != ConnectionState::restarted)
    return become(ConnectionState::stale, "no verified frame for stale_after");
  return std::nullopt;
}

}  // namespace lungstream::sdk
