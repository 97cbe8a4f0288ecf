#include "time_responder.h"

#include <chrono>
#include <string>

namespace lungstream::server {
namespace {

// A burst of requests is taken rather than overwritten before the buckets
// judge it; the stream-id filter leaves one instance.
constexpr std::int32_t kRequestHistory = 64;
constexpr std::size_t kTakeBatch = 64;

std::int64_t server_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Result<std::unique_ptr<TimeResponder>> TimeResponder::start(const dds::Participant& participant,
                                                            const std::string& stream_id) {
  dds::ReaderOptions options;
  options.only_stream_id = stream_id;
  options.history_depth = kRequestHistory;
  auto requests = dds::Reader::create(participant, proto::kTimeRequestTopic, options);
  if (!requests) return requests.error();
  auto replies = dds::Writer::create(participant, proto::kTimeReplyTopic);
  if (!replies) return replies.error();
  auto waitset = dds::WaitSet::create(participant);
  if (!waitset) return waitset.error();
  return std::unique_ptr<TimeResponder>(new TimeResponder(
      std::move(requests).value(), std::move(replies).value(), std::move(waitset).value(),
      stream_id));
}

TimeResponder::TimeResponder(dds::Reader requests, dds::Writer replies, dds::WaitSet waitset,
                             const std::string& stream_id)
    : requests_(std::move(requests)),
      replies_(std::move(replies)),
      waitset_(std::move(waitset)),
      answers_(stream_id, std::chrono::steady_clock::now()) {
  waitset_.attach(requests_);
  thread_ = std::thread([this] { run(); });
}

TimeResponder::~TimeResponder() { stop(); }

void TimeResponder::stop() {
  if (!thread_.joinable()) return;
  stopping_ = true;
  waitset_.wake();
  thread_.join();
}

void TimeResponder::take_all() {
  requests_.take(
      [&](const dds::EnvelopeView& e) {
        const std::int64_t t2 = server_now_ns();
        const std::lock_guard lock(mutex_);
        std::optional<v1::TimeReply> reply =
            answers_.answer(e.protocol_version, e.payload, std::to_string(e.publication_handle),
                            t2, std::chrono::steady_clock::now());
        if (!reply) return;
        reply->set_server_send_ns(server_now_ns());
        const std::string bytes = reply->SerializeAsString();
        const std::span<const std::uint8_t> payload{
            reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()};
        if (!replies_.write(reply->client_id(), reply->request_seq(), payload)) answers_.unsent();
      },
      kTakeBatch);
}

void TimeResponder::run() {
  while (!stopping_.load()) {
    waitset_.wait(std::chrono::milliseconds(200));
    if (stopping_.load()) break;
    take_all();
  }
}

TimeCounters TimeResponder::counters() const {
  const std::lock_guard lock(mutex_);
  return answers_.counters();
}

}  // namespace lungstream::server
