#include "clock_sync.h"

#include <algorithm>
#include <utility>

#include "log.h"

namespace lungstream::sdk {
namespace {

// The reply topic's key is a SmallEnvelope stream id: 128 bytes at most.
constexpr std::size_t kMaxReplyKeyBytes = 128;

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

ClockSync ClockSync::create(const dds::Participant& participant, std::string client_id) {
  const auto without_clock = [&](const lungstream::Error& why) {
    log::warn("no clock estimate: the time topics cannot be created ({}); display times are "
              "taken as the server's (offset 0)",
              why.message);
    return ClockSync(std::nullopt, std::nullopt, std::move(client_id));
  };
  lungstream::Result<dds::Writer> requests =
      dds::Writer::create(participant, proto::kTimeRequestTopic);
  if (!requests) return without_clock(requests.error());
  dds::ReaderOptions mine;
  mine.only_stream_id = client_id.size() <= kMaxReplyKeyBytes ? client_id : std::string("\x01");
  mine.max_keys = 1;
  lungstream::Result<dds::Reader> replies =
      dds::Reader::create(participant, proto::kTimeReplyTopic, mine);
  if (!replies) return without_clock(replies.error());
  return ClockSync(std::move(requests).value(), std::move(replies).value(), std::move(client_id));
}

ClockSync::ClockSync(std::optional<dds::Writer> requests, std::optional<dds::Reader> replies,
                     std::string client_id)
    : requests_(std::move(requests)),
      replies_(std::move(replies)),
      client_id_(std::move(client_id)),
      enabled_(requests_ && replies_) {
  if (enabled_ && client_id_.size() > kMaxReplyKeyBytes) {
    enabled_ = false;
    log::warn("client id of {} bytes is longer than a time reply's key ({} bytes): no clock estimate",
              client_id_.size(), kMaxReplyKeyBytes);
  }
}

void ClockSync::maybe_request(const std::string& stream_id, const std::string& server_id,
                              ServerClock& clock, Clock::time_point now) {
  if (!enabled_ || server_id.empty()) return;
  if (server_id != server_id_) {
    earlier_jumps_ += filter_.jumps();
    filter_ = ClockFilter();
    outstanding_.clear();
    server_id_ = server_id;
  }
  const auto interval = filter_.estimate().valid ? kInterval : kFastInterval;
  if (now - last_request_ < interval) return;
  last_request_ = now;
  v1::TimeRequest request;
  request.set_stream_id(stream_id);
  request.set_protocol_version(proto::kProtocolVersion);
  request.set_client_id(client_id_);
  request.set_request_seq(++seq_);
  const std::int64_t t1 = clock.client_now_ns();
  request.set_client_send_ns(t1);
  const std::string bytes = request.SerializeAsString();
  if (lungstream::Status s = requests_->write(stream_id, seq_, bytes_of(bytes)); !s)
    return log::debug("time request: {}", s.error().message);
  outstanding_.push_back({seq_, t1});
  if (outstanding_.size() > kMaxOutstanding) outstanding_.pop_front();
}

std::string ClockSync::check(const v1::TimeReply& reply, std::int64_t t4,
                             const std::string& writer) {
  if (writer.empty() || writer != server_id_)
    return "a time reply from " + (writer.empty() ? std::string("an unknown writer") : writer) +
           ", not the followed server";
  if (reply.client_id() != client_id_) return "a time reply for client '" + reply.client_id() + "'";
  const auto it = std::find_if(outstanding_.begin(), outstanding_.end(),
                               [&](const Outstanding& o) { return o.seq == reply.request_seq(); });
  if (it == outstanding_.end())
    return "a time reply to request " + std::to_string(reply.request_seq()) +
           ", which is not outstanding";
  if (reply.client_send_ns() != it->t1) return "a time reply that does not echo its request's time";
  const std::int64_t t1 = it->t1, t2 = reply.server_receive_ns(), t3 = reply.server_send_ns();
  if (t4 < t1) return "a time reply received before its request was sent (client clock set back?)";
  if (t3 < t2 || t3 - t2 > kMaxRoundTripNs)
    return "a time reply whose server took " + std::to_string(t3 - t2) + " ns to answer";
  if ((t4 - t1) - (t3 - t2) < 0 || t4 - t1 > kMaxRoundTripNs)
    return "a time reply whose round trip is " + std::to_string((t4 - t1) - (t3 - t2)) + " ns";
  return {};
}

void ClockSync::take_replies(const std::string& stream_id, ServerClock& clock) {
  if (!replies_) return;
  replies_->take([&](const dds::EnvelopeView& e) {
    const std::int64_t t4 = clock.client_now_ns();
    if (!enabled_ || server_id_.empty()) return refuse("a time reply before any request", clock);
    if (e.protocol_version != proto::kProtocolVersion)
      return refuse("a time reply envelope of protocol version " +
                        std::to_string(e.protocol_version),
                    clock);
    lungstream::Result<v1::TimeReply> reply = proto::parse_time_reply(e.payload, stream_id);
    if (!reply) return refuse(reply.error().message, clock);
    if (std::string why = check(*reply, t4, replies_->writer_participant(e.publication_handle));
        !why.empty())
      return refuse(why, clock);
    std::erase_if(outstanding_, [&](const Outstanding& o) { return o.seq <= reply->request_seq(); });
    ++exchanges_;
    if (filter_.add({reply->client_send_ns(), reply->server_receive_ns(),
                     reply->server_send_ns(), t4}))
      log::warn("the client's clock jumped (the server's clock now reads {:.3f} ms ahead of it): "
                "estimating anew",
                static_cast<double>(filter_.estimate().offset_ns) / 1e6);
    publish(clock);
  });
}

void ClockSync::refuse(const std::string& why, ServerClock& clock) {
  ++refused_;
  publish(clock);
  const auto now = Clock::now();
  if (now - last_refusal_log_ < std::chrono::seconds(1)) return;
  last_refusal_log_ = now;
  log::warn("refused a time reply ({} so far): {}", refused_, why);
}

void ClockSync::publish(ServerClock& clock) {
  const FilterEstimate& f = filter_.estimate();
  ClockEstimate e;
  e.valid = f.valid;
  e.offset_ns = f.offset_ns;
  e.drift_ppm = f.drift_ppm;
  e.round_trip_ns = f.round_trip_ns;
  e.uncertainty_ns = f.uncertainty_ns;
  e.exchanges = exchanges_;
  e.clock_jumps = earlier_jumps_ + filter_.jumps();
  e.replies_refused = refused_;
  clock.set(e, f.reference_client_ns);
}

}  // namespace lungstream::sdk
