#include "control_receiver.h"

#include <algorithm>
#include <chrono>
#include <string>

namespace lungstream::server {
namespace {

// A few seconds of a busy client's requests; with the stream-id filter there
// is one instance, so this is also the bound on what the history holds.
constexpr std::int32_t kControlHistory = 256;
constexpr std::int32_t kStatusHistory = 64;
// The filter leaves only our own stream id; the limit is a second fence.
constexpr std::int32_t kMaxInstances = 4;
// Samples taken per reader before the others get a turn.
constexpr std::size_t kTakeBatch = 256;
// Writers whose envelope seqs are followed (the least recently seen forgotten).
constexpr std::size_t kWritersFollowed = 256;
// A sender chooses its seqs: one jump counts at most this many as unseen.
constexpr std::uint64_t kMaxGap = 1u << 20;

}  // namespace

Result<std::unique_ptr<ControlReceiver>> ControlReceiver::start(
    const dds::Participant& participant, const std::string& stream_id, ControlHandler& control,
    StatusBoard& status) {
  dds::ReaderOptions options;
  options.only_stream_id = stream_id;
  options.max_instances = kMaxInstances;
  options.history_depth = kControlHistory;
  auto control_reader = dds::Reader::create(participant, proto::kControlTopic, options);
  if (!control_reader) return control_reader.error();
  auto breathing_reader = dds::Reader::create(participant, proto::kBreathingControlTopic, options);
  if (!breathing_reader) return breathing_reader.error();
  options.history_depth = kStatusHistory;
  auto status_reader = dds::Reader::create(participant, proto::kStatusTopic, options);
  if (!status_reader) return status_reader.error();
  auto waitset = dds::WaitSet::create(participant);
  if (!waitset) return waitset.error();
  return std::unique_ptr<ControlReceiver>(new ControlReceiver(
      std::move(control_reader).value(), std::move(breathing_reader).value(),
      std::move(status_reader).value(), std::move(waitset).value(), control, status));
}

ControlReceiver::ControlReceiver(dds::Reader control, dds::Reader breathing, dds::Reader status,
                                 dds::WaitSet waitset, ControlHandler& handler, StatusBoard& board)
    : control_reader_(std::move(control)),
      breathing_reader_(std::move(breathing)),
      status_reader_(std::move(status)),
      waitset_(std::move(waitset)),
      handler_(handler),
      board_(board),
      last_seq_(kWritersFollowed) {
  waitset_.attach(control_reader_);
  waitset_.attach(breathing_reader_);
  waitset_.attach(status_reader_);
  thread_ = std::thread([this] { run(); });
}

ControlReceiver::~ControlReceiver() { stop(); }

void ControlReceiver::stop() {
  if (!thread_.joinable()) return;
  stopping_ = true;
  waitset_.wake();
  thread_.join();
  take_all();  // what arrived before the stop still counts
}

void ControlReceiver::take_all() {
  control_reader_.take(
      [&](const dds::EnvelopeView& e) {
        count_unseen(e);
        handler_.handle(ControlTopic::control, e.stream_id, e.protocol_version, e.payload,
                        e.publication_handle);
      },
      kTakeBatch);
  breathing_reader_.take(
      [&](const dds::EnvelopeView& e) {
        count_unseen(e);
        handler_.handle(ControlTopic::breathing_control, e.stream_id, e.protocol_version,
                        e.payload, e.publication_handle);
      },
      kTakeBatch);
  status_reader_.take(
      [&](const dds::EnvelopeView& e) { board_.handle(e.stream_id, e.protocol_version, e.payload); },
      kTakeBatch);
}

void ControlReceiver::count_unseen(const dds::EnvelopeView& e) {
  bool first = false;
  std::uint64_t& last = last_seq_
                            .find_or_add(std::to_string(e.publication_handle),
                                         std::chrono::steady_clock::now(),
                                         [&] {
                                           first = true;
                                           return e.seq;
                                         })
                            .value;
  if (!first && e.seq > last + 1) unseen_ += std::min(e.seq - last - 1, kMaxGap);
  last = std::max(last, e.seq);
}

void ControlReceiver::run() {
  while (!stopping_.load()) {
    waitset_.wait(std::chrono::milliseconds(200));
    if (stopping_.load()) break;
    take_all();
    handler_.flush_log();
  }
}

DdsRefusals ControlReceiver::refusals() const {
  DdsRefusals r;
  for (const dds::Reader* reader : {&control_reader_, &breathing_reader_, &status_reader_}) {
    r.other_streams += reader->filtered();
    const dds::ReaderRefusals refused = reader->refused();
    r.rejected += refused.rejected;
    r.lost += refused.lost;
  }
  r.unseen = unseen_.load();
  return r;
}

}  // namespace lungstream::server
