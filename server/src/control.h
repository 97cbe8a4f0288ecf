// What the server does with the control topic: every envelope is checked
// (size, protocol version, parse_control against our stream id) before
// anything looks at it; keyframe requests are coalesced into at most one
// forced keyframe per frame; breathing changes are honoured only when the
// server allows them, and only with values the PV model accepts.
//
// Contract: safe for untrusted input, whatever the bytes: a bad message is
// rejected, counted and (at most once a second) logged, never thrown. An
// envelope keyed with another stream's id is that stream's business and is
// ignored silently. Not thread-safe (the frame loop owns it).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "lungstream/pv/pv.h"
#include "lungstream/result.h"
#include "lungstream/v1/control.pb.h"

namespace lungstream::server {

// A Control message is a few dozen bytes; anything far larger is hostile.
inline constexpr std::size_t kMaxControlBytes = 64 * 1024;

// The breathing a stream runs: the patient and the preset name it came from.
struct Breathing {
  pv::Patient patient;
  std::string preset;  // empty when set one value at a time
};

// The breathing after `change`, validated (pv::validate). Errors
// (invalid_argument): an unknown preset, a value out of range.
Result<Breathing> apply_breathing_change(const Breathing& current,
                                         const v1::BreathingChange& change);

struct ControlCounters {
  std::uint64_t received = 0;           // envelopes for this stream
  std::uint64_t rejected = 0;           // of those, refused
  std::uint64_t keyframe_requests = 0;  // accepted KeyframeRequests
  std::uint64_t breathing_changes = 0;  // accepted BreathingChanges
  std::uint64_t other_streams = 0;      // envelopes of other streams, ignored
};

class ControlHandler {
 public:
  using Clock = std::chrono::steady_clock;

  // Beyond pv::validate, a breathing change must pass this check (the
  // pipeline's: can the mesh's model reach its volumes?).
  using BreathingCheck = std::function<Status(const Breathing&)>;

  ControlHandler(std::string stream_id, bool allow_breathing_changes, Breathing breathing,
                 BreathingCheck check = {});

  // One envelope of the control topic, as DDS delivered it.
  void handle(std::string_view envelope_stream_id, std::uint32_t envelope_protocol_version,
              std::span<const std::uint8_t> payload, Clock::time_point now = Clock::now());

  // Whether a keyframe was requested since the last call (true at most once
  // for any number of requests in between).
  bool take_keyframe_request();
  // The breathing to switch to, when a change was accepted since the last
  // call (the last one wins).
  std::optional<Breathing> take_breathing_change();

  const Breathing& breathing() const { return breathing_; }
  const ControlCounters& counters() const { return counters_; }

  // Logs the requests and rejections since the last line, if any and if a
  // second has passed since then. handle() calls it; call it once per frame
  // too so a quiet spell still reports the last burst.
  void flush_log(Clock::time_point now = Clock::now(), bool force = false);

 private:
  void reject(const std::string& why);

  std::string stream_id_;
  bool allow_breathing_changes_;
  Breathing breathing_;
  BreathingCheck check_;
  bool keyframe_requested_ = false;
  std::optional<Breathing> pending_change_;
  ControlCounters counters_;
  // Rate-limited logging.
  Clock::time_point last_log_{};
  std::uint64_t unlogged_requests_ = 0, unlogged_rejections_ = 0;
  std::string last_rejection_;
};

}  // namespace lungstream::server
