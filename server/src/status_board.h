// What the server makes of the status topic: each client's newest
// ClientStatus (parsed against our stream id), kept per client_id in a
// bounded table, and the aggregate the metrics show: how many clients
// reported in the last reporting window, the worst presentation delay and
// checksum failures among them; and, per client, how it presents the stream
// (its playout delay, its estimate of our clock, its late frames).
//
// Contract: safe for untrusted input (a bad status is counted, never
// thrown); per-client state bounded by max_clients (least recently seen
// evicted). Thread-safe (one mutex; the control receiver's thread writes,
// the frame loop reads).
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bounded_table.h"

namespace lungstream::server {

struct StatusSummary {
  std::uint64_t received = 0;           // envelopes for this stream
  std::uint64_t rejected = 0;           // of those, unparsable or without a client id
  std::uint64_t clients = 0;            // clients in the table
  std::uint64_t clients_evicted = 0;
  std::uint64_t clients_reporting = 0;  // seen within the window
  double presentation_delay_ms_max = 0.0;
  std::uint64_t checksum_failures = 0;  // summed over the reporting clients
};

// One client's newest report of how it presents the stream.
struct ClientPresentation {
  std::string client_id;
  double presentation_delay_ms = 0.0;
  double clock_offset_ms = 0.0;        // its estimate of our clock minus its own
  double clock_uncertainty_ms = -1.0;  // -1: no valid estimate yet
  std::uint64_t late_frames = 0;
};

class StatusBoard {
 public:
  using Clock = std::chrono::steady_clock;

  StatusBoard(std::string stream_id, std::size_t max_clients = 256,
              std::chrono::seconds window = std::chrono::seconds(10));

  void handle(std::string_view envelope_stream_id, std::uint32_t envelope_protocol_version,
              std::span<const std::uint8_t> payload, Clock::time_point now = Clock::now());
  StatusSummary summary(Clock::time_point now = Clock::now()) const;
  // The clients seen within the window, by client id (at most max_clients).
  std::vector<ClientPresentation> clients(Clock::time_point now = Clock::now()) const;

 private:
  struct Latest {
    double presentation_delay_ms = 0.0;
    std::uint64_t checksum_failures = 0;
    double clock_offset_ms = 0.0, clock_uncertainty_ms = -1.0;
    std::uint64_t late_frames = 0;
  };
  const std::string stream_id_;
  const std::chrono::seconds window_;
  mutable std::mutex mutex_;
  BoundedTable<Latest> clients_;
  std::uint64_t received_ = 0, rejected_ = 0;
};

}  // namespace lungstream::server
