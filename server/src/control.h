// What the server does with the client-to-server control topics: every
// envelope is checked (size, protocol version, parse_control against our
// stream id) before anything looks at it; then the sender is admitted by the
// client table, keyed by its DDS writer (the publication handle, which the
// sender cannot choose, unlike its client_id: rotating client ids buys no
// fresh budget, and a spoofed id cannot drain its owner's): duplicates by
// writer + request_seq dropped, a token bucket per writer, then one token
// bucket for all senders together; keyframe requests are coalesced into
// at most one forced keyframe per frame and at most keyframe_rate_per_s in
// all (a request beyond that waits for the next token, it is never lost);
// breathing changes come only on the breathing_control topic, only when the
// server allows them, only with values the PV model accepts, and are
// applied at most once per breathing_interval (the newest change wins).
//
// Contract: safe for untrusted input, whatever the bytes: a bad message is
// rejected, counted and (at most once a second) logged, never thrown. Per-
// client state is bounded by ControlLimits::max_clients (the least recently
// seen client is evicted). An envelope keyed with another stream's id is
// that stream's business and is counted in other_streams only.
// Thread-safe: the control receiver's thread calls handle(), the frame loop
// the take_ functions; each call holds one mutex for one message.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bounded_table.h"
#include "lungstream/proto/proto.h"
#include "lungstream/pv/pv.h"
#include "lungstream/result.h"
#include "lungstream/v1/control.pb.h"
#include "token_bucket.h"

namespace lungstream::server {

// A Control message is a few dozen bytes; the SmallEnvelope bound already
// keeps anything larger out of DDS.
inline constexpr std::size_t kMaxControlBytes = proto::kSmallPayloadMaxBytes;

// The breathing a stream runs: the patient and the preset name it came from.
struct Breathing {
  pv::Patient patient;
  std::string preset;  // empty when set one value at a time
};

// The breathing after `change`, validated (pv::validate). Errors
// (invalid_argument): an unknown preset, a value out of range.
Result<Breathing> apply_breathing_change(const Breathing& current,
                                         const v1::BreathingChange& change);

// Which topic a control envelope came on.
enum class ControlTopic { control, breathing_control };

struct ControlLimits {
  std::size_t max_clients = 256;      // per-client entries kept
  double client_rate_per_s = 5.0;     // control messages per client
  double client_burst = 10.0;
  double total_rate_per_s = 100.0;    // control messages admitted, all writers together
  double total_burst = 200.0;
  double keyframe_rate_per_s = 10.0;  // forced keyframes from requests, all clients
  double keyframe_burst = 10.0;
  std::chrono::milliseconds breathing_interval{1000};  // between applied changes
};

struct ControlCounters {
  std::uint64_t received = 0;              // envelopes for this stream, both topics
  std::uint64_t rejected = 0;              // of those, refused (all reasons below included)
  std::uint64_t keyframe_requests = 0;     // accepted KeyframeRequests
  std::uint64_t breathing_changes = 0;     // accepted BreathingChanges
  std::uint64_t breathing_applied = 0;     // of those, applied (the rest were coalesced)
  std::uint64_t other_streams = 0;         // envelopes of other streams, ignored
  std::uint64_t rate_limited = 0;          // refused by the sender's token bucket
  std::uint64_t total_rate_limited = 0;    // refused by the bucket all senders share
  std::uint64_t duplicates = 0;            // request_seq already seen from that client
  std::uint64_t breathing_on_control = 0;  // BreathingChanges sent on the control topic
  std::uint64_t breathing_refused = 0;     // BreathingChanges without --allow-breathing-changes
  std::uint64_t breathing_coalesced = 0;   // accepted changes a newer one replaced unapplied
  std::uint64_t clients = 0;               // clients in the table now
  std::uint64_t clients_evicted = 0;       // entries pushed out by newer clients
};

// One sender's counts, for --stats-json: its DDS writer and the client_id it
// last gave (for reporting only).
struct ClientControlCounts {
  std::uint64_t writer = 0;
  std::string client_id;
  std::uint64_t accepted = 0, rate_limited = 0, duplicates = 0;
};

class ControlHandler {
 public:
  using Clock = std::chrono::steady_clock;

  // Beyond pv::validate, a breathing change must pass this check (the
  // pipeline's: can the mesh's model reach its volumes?).
  using BreathingCheck = std::function<Status(const Breathing&)>;

  ControlHandler(std::string stream_id, bool allow_breathing_changes, Breathing breathing,
                 BreathingCheck check = {}, ControlLimits limits = {});

  // One envelope of a control topic, as DDS delivered it; writer is the DDS
  // publication handle (a new writer under a known client_id, a restarted
  // client, starts its request_seq afresh).
  void handle(ControlTopic topic, std::string_view envelope_stream_id,
              std::uint32_t envelope_protocol_version, std::span<const std::uint8_t> payload,
              std::uint64_t writer = 0, Clock::time_point now = Clock::now());

  // Whether a keyframe is due for the requests since the last true (true at
  // most once for any number of requests in between, and no more often than
  // the keyframe rate allows; a request waits, it is not dropped).
  bool take_keyframe_request(Clock::time_point now = Clock::now());
  // The breathing to switch to, when a change was accepted and the last one
  // was applied at least breathing_interval ago (the newest change wins).
  std::optional<Breathing> take_breathing_change(Clock::time_point now = Clock::now());

  Breathing breathing() const;
  ControlCounters counters() const;
  std::vector<ClientControlCounts> clients() const;

  // Logs the requests and rejections since the last line, if any and if a
  // second has passed since then. handle() calls it; call it once per frame
  // too so a quiet spell still reports the last burst.
  void flush_log(Clock::time_point now = Clock::now(), bool force = false);

 private:
  struct Client {
    TokenBucket bucket;
    std::uint64_t last_request_seq = 0;
    ClientControlCounts counts;
  };
  enum class Admission { accepted, duplicate, rate_limited, total_rate_limited };

  Admission admit(const v1::Control& control, std::uint64_t writer, Clock::time_point now);
  // admit(), with a refusal counted and logged as `what`.
  bool admitted(const v1::Control& control, std::uint64_t writer, Clock::time_point now,
                std::string_view what);
  void handle_keyframe_request(const v1::Control& control, std::uint64_t writer,
                               Clock::time_point now);
  void handle_breathing_change(const v1::Control& control, std::uint64_t writer,
                               Clock::time_point now);
  void reject(const std::string& why);
  void flush_log_locked(Clock::time_point now, bool force);

  const std::string stream_id_;
  const bool allow_breathing_changes_;
  const ControlLimits limits_;
  const BreathingCheck check_;
  mutable std::mutex mutex_;
  Breathing breathing_;
  BoundedTable<Client> clients_;
  TokenBucket total_bucket_;
  TokenBucket keyframe_bucket_;
  bool keyframe_requested_ = false;
  std::optional<Breathing> pending_change_;
  std::optional<Clock::time_point> last_change_applied_;
  ControlCounters counters_;
  // Rate-limited logging.
  Clock::time_point last_log_{};
  std::uint64_t unlogged_requests_ = 0, unlogged_rejections_ = 0;
  std::string last_rejection_;
};

}  // namespace lungstream::server
