// The DDS side of the clock estimate: sends TimeRequests to the followed
// stream's server (10 Hz until the estimate is valid, then 1 Hz), takes the
// TimeReplies addressed to this client (its reader keeps only its own
// client id's, inside Cyclone), refuses any reply that is not the answer to
// a request still outstanding from the pinned server, feeds the ClockFilter
// and publishes its estimate on the ServerClock.
//
// Contract: the worker thread only. When Cyclone refuses the time topics (a
// permissions file without them), create() logs why and returns a ClockSync
// that never asks: the estimate stays invalid and the offset 0, and the
// stream is followed as before. Every reply is untrusted: a refused one is
// counted (ClockEstimate::replies_refused) and changes nothing else.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "clock_filter.h"
#include "lungstream/proto/dds.h"
#include "server_clock.h"

namespace lungstream::sdk {

class ClockSync {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::milliseconds kFastInterval{100};
  static constexpr std::chrono::milliseconds kInterval{1000};
  // A reply later than this after its request is refused (and the request
  // forgotten): a delay that long says nothing about the offset.
  static constexpr std::int64_t kMaxRoundTripNs = 1'000'000'000;
  static constexpr std::size_t kMaxOutstanding = 16;

  static ClockSync create(const dds::Participant& participant, std::string client_id);

  // The reply reader, for the worker's waitset (a reply taken late spoils
  // t4); null when the time topics were refused.
  const dds::Reader* replies() const { return replies_ ? &*replies_ : nullptr; }
  // Sends a request to stream_id's server when one is due. A server other
  // than the last one (a restart, another host) starts the estimate anew.
  void maybe_request(const std::string& stream_id, const std::string& server_id,
                     ServerClock& clock, Clock::time_point now);
  // Takes every reply now, t4 read as each is taken.
  void take_replies(const std::string& stream_id, ServerClock& clock);

 private:
  struct Outstanding {
    std::uint64_t seq;
    std::int64_t t1;
  };
  ClockSync(std::optional<dds::Writer> requests, std::optional<dds::Reader> replies,
            std::string client_id);
  // The one-line reason a reply is refused, or empty when it is accepted.
  std::string check(const v1::TimeReply& reply, std::int64_t t4, const std::string& writer);
  void refuse(const std::string& why, ServerClock& clock);
  void publish(ServerClock& clock);

  std::optional<dds::Writer> requests_;
  std::optional<dds::Reader> replies_;
  std::string client_id_;
  // False without the time topics, or with a client id too long for the
  // reply's key (it cannot be answered).
  bool enabled_ = true;
  std::string server_id_;  // the server the estimate is of
  ClockFilter filter_;
  std::deque<Outstanding> outstanding_;
  std::uint64_t seq_ = 0, exchanges_ = 0, refused_ = 0, earlier_jumps_ = 0;
  Clock::time_point last_request_{}, last_refusal_log_{};
};

}  // namespace lungstream::sdk
