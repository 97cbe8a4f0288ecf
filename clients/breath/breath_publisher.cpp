#include "breath_publisher.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

namespace lungstream::breath {
namespace {

using Clock = std::chrono::steady_clock;

// The server takes at most this many samples of one message.
constexpr std::size_t kMaxBatch = 1024;

double monotonic_s(Clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

v1::BreathSample to_wire(const pv::BreathSample& s, double sensor_time_s) {
  v1::BreathSample out;
  out.set_sensor_time_s(sensor_time_s);
  if (s.flow_ml_s) out.set_flow_ml_s(*s.flow_ml_s);
  if (s.volume_ml) out.set_volume_ml(*s.volume_ml);
  if (s.pressure_cmh2o) out.set_pressure_cmh2o(*s.pressure_cmh2o);
  return out;
}

}  // namespace

Result<PublishCounts> publish_trace(const std::vector<pv::BreathSample>& trace,
                                    const PublishOptions& o, const std::atomic<bool>& stop) {
  auto participant = dds::Participant::create({o.domain, o.dds_config, o.security_dir});
  if (!participant) return participant.error();
  auto writer = dds::Writer::create(*participant, proto::kBreathTopic);
  if (!writer) return writer.error();

  const double t0 = trace.front().time_s;
  const double span = trace.back().time_s - t0;
  const double period = span + (trace.size() > 1 ? span / static_cast<double>(trace.size() - 1) : 0.01);
  const auto batch = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::milli>(o.batch_ms));
  const Clock::time_point start = Clock::now();
  auto due = [&](std::size_t i, std::uint64_t loops) {
    const double since = (trace[i].time_s - t0 + static_cast<double>(loops) * period) / o.speed;
    return start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(since));
  };

  PublishCounts counts;
  std::size_t next = 0;
  Clock::time_point next_log = start + std::chrono::seconds(1);
  v1::BreathSamples message;
  std::string bytes;
  Clock::time_point tick = start;
  while (!stop.load() && next < trace.size()) {
    // One message per batch interval, with every sample due by its end.
    tick += batch;
    std::this_thread::sleep_until(tick);
    message.Clear();
    message.set_stream_id(o.stream_id);
    message.set_protocol_version(proto::kProtocolVersion);
    message.set_sensor_id(o.sensor_id);
    while (next < trace.size() && static_cast<std::size_t>(message.samples_size()) < kMaxBatch) {
      const Clock::time_point at = due(next, counts.loops);
      if (at > tick) break;
      *message.add_samples() = to_wire(trace[next], monotonic_s(at));
      if (++next == trace.size() && o.loop) {
        next = 0;
        ++counts.loops;
      }
    }
    if (message.samples_size() == 0) continue;
    message.SerializeToString(&bytes);
    const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
    if (auto status = writer->write(o.stream_id, ++counts.messages, {data, bytes.size()}); !status)
      return status.error();
    counts.samples += static_cast<std::uint64_t>(message.samples_size());
    if (tick >= next_log) {
      spdlog::info("{} samples in {} messages, {} matched reader(s)", counts.samples,
                   counts.messages, writer->matched_readers());
      next_log += std::chrono::seconds(1);
    }
  }
  return counts;
}

}  // namespace lungstream::breath
