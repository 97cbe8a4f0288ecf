#include "time_answers.h"

#include <utility>

namespace lungstream::server {

TimeAnswers::TimeAnswers(std::string stream_id, Clock::time_point now)
    : stream_id_(std::move(stream_id)), total_(kTotalRate, kTotalBurst, now) {}

std::optional<v1::TimeReply> TimeAnswers::answer(std::uint32_t envelope_protocol_version,
                                                 std::span<const std::uint8_t> payload,
                                                 std::string_view writer, std::int64_t t2,
                                                 Clock::time_point now) {
  ++counters_.received;
  if (envelope_protocol_version != proto::kProtocolVersion) {
    ++counters_.rejected;
    return std::nullopt;
  }
  Result<v1::TimeRequest> request = proto::parse_time_request(payload, stream_id_);
  if (!request || request->client_id().empty() ||
      request->client_id().size() > kMaxClientIdBytes || request->request_seq() == 0) {
    ++counters_.rejected;
    return std::nullopt;
  }
  TokenBucket& bucket =
      writers_.find_or_add(writer, now, [&] { return TokenBucket(kPerWriterRate, kPerWriterBurst, now); })
          .value;
  // The writer's token first: a flooding writer must not drain the stream's.
  if (!bucket.take(now) || !total_.take(now)) {
    ++counters_.rate_limited;
    return std::nullopt;
  }
  v1::TimeReply reply;
  reply.set_stream_id(stream_id_);
  reply.set_protocol_version(proto::kProtocolVersion);
  reply.set_client_id(request->client_id());
  reply.set_request_seq(request->request_seq());
  reply.set_client_send_ns(request->client_send_ns());
  reply.set_server_receive_ns(t2);
  ++counters_.replied;
  return reply;
}

TimeCounters TimeAnswers::counters() const {
  TimeCounters c = counters_;
  c.writers = writers_.size();
  c.writers_evicted = writers_.evicted();
  return c;
}

}  // namespace lungstream::server
