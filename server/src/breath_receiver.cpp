#include "breath_receiver.h"

#include <spdlog/spdlog.h>

#include <chrono>

namespace lungstream::server {
namespace {

// A second of batches from a fast sensor; taken often, so rarely full.
constexpr std::int32_t kBreathHistory = 64;
constexpr std::int32_t kMaxInstances = 4;
constexpr std::size_t kTakeBatch = 64;

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

pv::BreathSample from_wire(const v1::BreathSample& s) {
  pv::BreathSample out;
  out.time_s = s.sensor_time_s();
  if (s.has_flow_ml_s()) out.flow_ml_s = s.flow_ml_s();
  if (s.has_volume_ml()) out.volume_ml = s.volume_ml();
  if (s.has_pressure_cmh2o()) out.pressure_cmh2o = s.pressure_cmh2o();
  return out;
}

}  // namespace

Result<std::unique_ptr<BreathReceiver>> BreathReceiver::start(const dds::Participant& participant,
                                                              const std::string& stream_id,
                                                              BreathQueue& queue) {
  dds::ReaderOptions options;
  options.only_stream_id = stream_id;
  options.max_instances = kMaxInstances;
  options.history_depth = kBreathHistory;
  auto reader = dds::Reader::create(participant, proto::kBreathTopic, options);
  if (!reader) return reader.error();
  auto waitset = dds::WaitSet::create(participant);
  if (!waitset) return waitset.error();
  return std::unique_ptr<BreathReceiver>(new BreathReceiver(
      std::move(reader).value(), std::move(waitset).value(), stream_id, queue));
}

BreathReceiver::BreathReceiver(dds::Reader reader, dds::WaitSet waitset, std::string stream_id,
                               BreathQueue& queue)
    : reader_(std::move(reader)),
      waitset_(std::move(waitset)),
      stream_id_(std::move(stream_id)),
      queue_(queue) {
  waitset_.attach(reader_);
  thread_ = std::thread([this] { run(); });
}

BreathReceiver::~BreathReceiver() { stop(); }

void BreathReceiver::stop() {
  if (!thread_.joinable()) return;
  stopping_ = true;
  waitset_.wake();
  thread_.join();
}

void BreathReceiver::handle(const dds::EnvelopeView& e) {
  auto message = proto::parse_breath_samples(e.payload, stream_id_);
  const std::int64_t arrival_ns = system_now_ns();
  const auto arrived = std::chrono::steady_clock::now();
  const std::lock_guard lock(counts_mutex_);
  if (!message) {
    if (counts_.messages_rejected++ == 0)
      spdlog::warn("breath samples rejected (counted from now on): {}", message.error().message);
    return;
  }
  ++counts_.messages;
  const int n = message->samples_size();
  counts_.samples += static_cast<std::uint64_t>(n);
  for (int i = 0; i < n; ++i) {
    if (static_cast<std::size_t>(i) >= kMaxSamplesPerMessage) {
      counts_.over_message_limit += static_cast<std::uint64_t>(n - i);
      break;
    }
    const pv::BreathSample sample = from_wire(message->samples(i));
    if (check_.check(sample) != SampleVerdict::accepted) continue;
    queue_.push({clock_.map(sample.time_s, arrival_ns), arrived, sample});
  }
  counts_.rejected = check_.rejections();
  if (const auto offset = clock_.offset_ns()) counts_.sensor_clock_offset_s = static_cast<double>(*offset) / 1e9;
}

void BreathReceiver::take_all() {
  reader_.take([&](const dds::EnvelopeView& e) { handle(e); }, kTakeBatch);
}

void BreathReceiver::run() {
  while (!stopping_.load()) {
    waitset_.wait(std::chrono::milliseconds(200));
    if (stopping_.load()) break;
    take_all();
  }
}

BreathReceiverCounts BreathReceiver::counts() const {
  BreathReceiverCounts out;
  {
    const std::lock_guard lock(counts_mutex_);
    out = counts_;
  }
  out.other_streams = reader_.filtered();
  const dds::ReaderRefusals refused = reader_.refused();
  out.dds_lost = refused.lost + refused.rejected;
  return out;
}

}  // namespace lungstream::server
