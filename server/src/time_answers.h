// What the server answers to TimeRequests (proto/lungstream/v1/time.proto):
// a request is checked (our stream id and protocol version, a client id that
// fits the reply's key, a request seq) and answered only while its writer's
// token bucket (kPerWriterRate a second, kPerWriterBurst saved) and the
// stream's (kTotalRate, kTotalBurst) have a token, so no client, nor any
// number of writers together, makes the server reply faster than that.
// Buckets are kept per DDS writer, not per claimed client id, so a peer
// claiming another client's id does not spend that client's tokens.
//
// Contract: safe for untrusted input (a bad request is counted, never
// thrown); per-writer state bounded at kMaxWriters (least recently seen
// evicted). Pure (the caller passes the times); not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "bounded_table.h"
#include "lungstream/proto/proto.h"
#include "token_bucket.h"

namespace lungstream::server {

struct TimeCounters {
  std::uint64_t received = 0;      // requests for this stream
  std::uint64_t rejected = 0;      // unparsable, wrong version, bad client id or seq
  std::uint64_t rate_limited = 0;  // valid, but beyond the writer's or the stream's rate
  std::uint64_t replied = 0;       // replies written
  std::uint64_t writers = 0;       // writers with a bucket now
  std::uint64_t writers_evicted = 0;
};

class TimeAnswers {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr double kPerWriterRate = 20, kPerWriterBurst = 10;
  static constexpr double kTotalRate = 500, kTotalBurst = 100;
  static constexpr std::size_t kMaxWriters = 256;
  static constexpr std::size_t kMaxClientIdBytes = 128;  // the reply's key

  TimeAnswers(std::string stream_id, Clock::time_point now);

  // The reply to one request taken at server time t2 (t3 left for the
  // writer to set), or nothing when it is refused or rate-limited; `writer`
  // names the DDS writer it came from.
  std::optional<v1::TimeReply> answer(std::uint32_t envelope_protocol_version,
                                      std::span<const std::uint8_t> payload,
                                      std::string_view writer, std::int64_t t2,
                                      Clock::time_point now);
  // A reply that could not be written is not counted as replied.
  void unsent() { --counters_.replied; }
  TimeCounters counters() const;

 private:
  const std::string stream_id_;
  TokenBucket total_;
  BoundedTable<TokenBucket> writers_{kMaxWriters};
  TimeCounters counters_;
};

}  // namespace lungstream::server
