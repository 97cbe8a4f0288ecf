// Which remote participants of a secured domain took part and which never
// authenticated. Cyclone 0.10 reports no refused participant: a participant
// it has not authenticated still appears in the DCPSParticipant builtin topic
// (from its plain discovery message), but its endpoints never do, since they
// are announced only over the protected discovery channel after the handshake
// and access control succeed. Every lungstream program makes an endpoint as it
// joins, so a participant that shows none within the grace period, or leaves
// (or is evicted) without one, was refused: no certificate, a foreign CA, or
// permissions that fail.
//
// Contract: not thread-safe (one thread feeds it). Keys are any stable
// strings naming a participant (its GUID). At most `capacity` participants
// are followed; a new one when full evicts the one seen least recently, and
// an evicted participant that never authenticated counts as refused.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace lungstream::server {

struct ParticipantCounts {
  std::uint64_t discovered = 0;     // remote participants seen on the domain
  std::uint64_t authenticated = 0;  // showed an endpoint: took part
  std::uint64_t refused = 0;        // never showed one (see above)
  std::uint64_t evicted = 0;        // pushed out of the table by newer ones
};

class ParticipantLedger {
 public:
  using Clock = std::chrono::steady_clock;

  ParticipantLedger(Clock::duration grace, std::size_t capacity);

  void discovered(const std::string& participant, Clock::time_point now);
  // One of its endpoints was discovered (it may come before the participant).
  void endpoint_seen(const std::string& participant, Clock::time_point now);
  // True when it leaves unauthenticated: refused.
  bool left(const std::string& participant);
  // The participants whose grace period ended at now without an endpoint.
  std::vector<std::string> expire(Clock::time_point now);

  const ParticipantCounts& counts() const { return counts_; }

 private:
  enum class State { pending, authenticated, refused };
  struct Entry {
    State state = State::pending;
    Clock::time_point first_seen, last_seen;
  };
  // The participant's entry, made (evicting the stalest when full) if new.
  Entry& entry(const std::string& participant, Clock::time_point now);
  void evict_stalest();

  Clock::duration grace_;
  std::size_t capacity_;
  std::unordered_map<std::string, Entry> entries_;
  ParticipantCounts counts_;
};

}  // namespace lungstream::server
