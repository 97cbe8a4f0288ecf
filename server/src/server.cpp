#include "server.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <limits>
#include <memory>

#include "control.h"
#include "frame_pipeline.h"
#include "http_endpoint.h"
#include "lungstream/program/program.h"
#include "metrics_registry.h"
#include "run_stats.h"
#include "scheduler.h"
#include "stream_model.h"
#include "stream_publisher.h"

namespace lungstream::server {
namespace {

using Clock = std::chrono::steady_clock;
using program::report;

// CPU time of the whole process so far, in ms.
double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) / 1e6;
}

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr const char* kStages[] = {"deform", "quantize", "encode", "publish", "total"};

void declare_metrics(MetricsRegistry& m) {
  using T = MetricsRegistry::Type;
  m.declare("lungstream_server_info", T::gauge, "Always 1; the labels describe the stream");
  m.declare("lungstream_server_frames_published_total", T::counter, "Frames published, both kinds");
  m.declare("lungstream_server_keyframes_total", T::counter, "Keyframes published");
  m.declare("lungstream_server_forced_keyframes_total", T::counter,
            "Keyframes outside the schedule (client requests, breathing changes, failed writes)");
  m.declare("lungstream_server_frames_skipped_total", T::counter,
            "Frame slots skipped because the previous frame finished too late");
  m.declare("lungstream_server_publish_errors_total", T::counter, "DDS writes that failed");
  m.declare("lungstream_server_bytes_published_total", T::counter,
            "Serialized Frame bytes published");
  m.declare("lungstream_server_bytes_per_second", T::gauge,
            "Frame bytes per second over the last metrics interval");
  m.declare("lungstream_server_stage_seconds_total", T::counter, "Time spent per frame stage");
  m.declare("lungstream_server_stage_mean_ms", T::gauge,
            "Mean time per frame of each stage over the last metrics interval");
  m.declare("lungstream_server_matched_readers", T::gauge, "DDS readers matched, per topic");
  m.declare("lungstream_server_control_messages_total", T::counter,
            "Control messages received for this stream");
  m.declare("lungstream_server_control_messages_rejected_total", T::counter,
            "Control messages rejected (malformed, wrong version or stream, refused)");
  m.declare("lungstream_server_keyframe_requests_total", T::counter, "Keyframe requests accepted");
  m.declare("lungstream_server_breathing_changes_total", T::counter, "Breathing changes applied");
  m.declare("lungstream_server_vertices", T::gauge, "Vertices of the streamed mesh");
  m.declare("lungstream_server_rate_hz", T::gauge, "Configured frame rate");
}

// Sums over one metrics interval, for the log line and the interval gauges.
struct IntervalTotals {
  std::uint64_t frames = 0, keyframes = 0, bytes = 0;
  double stage_ms[5] = {0, 0, 0, 0, 0};
};

class Server {
 public:
  Server(const ServerConfig& config, StopSignal& stop) : config_(config), stop_(stop) {}
  int run();

 private:
  int setup();
  int loop();
  void produce_frame(std::uint64_t slot, Clock::time_point frame_start);
  void handle_control();
  void apply_breathing_changes(std::uint64_t slot);
  void update_metrics();
  void log_interval(Clock::time_point now);
  int finish();

  const ServerConfig& config_;
  StopSignal& stop_;
  StreamModel model_;
  std::unique_ptr<FramePipeline> pipeline_;
  std::optional<StreamPublisher> publisher_;
  MetricsRegistry metrics_;
  std::unique_ptr<MetricsEndpoint> endpoint_;
  std::unique_ptr<ControlHandler> control_;
  v1::StreamInfo info_;
  std::optional<FrameScheduler> scheduler_;
  RunStats stats_;
  IntervalTotals interval_;
  Clock::time_point run_start_{}, interval_start_{};

  std::uint64_t next_seq_ = 1;
  std::uint64_t last_keyframe_slot_ = 0;
  bool keyframe_pending_ = true;  // the first frame, or after a failed write or a change
  std::optional<std::uint64_t> previous_slot_;
  Clock::time_point previous_start_{};
  // Process CPU time when the GPU was started on the next frame ahead of its slot.
  std::optional<double> ahead_cpu_start_ms_;
  Clock::time_point last_publish_error_log_{};
};

int Server::setup() {
  StreamModelOptions model_options;
  model_options.mesh = config_.mesh;
  model_options.posture = config_.posture;
  model_options.step_mm = config_.step_mm;
  model_options.use_basis = config_.use_basis;
  model_options.threads = config_.threads;
  auto model = build_stream_model(model_options);
  if (!model) return report(model.error());
  model_ = std::move(model).value();

  auto pipeline = FramePipeline::create(model_, {config_.deformer, config_.gpu, config_.threads},
                                        config_.stream_id, config_.patient);
  if (!pipeline) return report(pipeline.error());
  pipeline_ = std::move(pipeline).value();

  auto publisher = StreamPublisher::create({config_.stream_id, config_.domain, config_.dds_config});
  if (!publisher) return report(publisher.error());
  publisher_.emplace(std::move(publisher).value());

  control_ = std::make_unique<ControlHandler>(
      config_.stream_id, config_.allow_breathing_changes,
      Breathing{config_.patient, config_.preset},
      [this](const Breathing& b) { return pipeline_->check_patient(b.patient); });

  declare_metrics(metrics_);
  metrics_.set("lungstream_server_info", 1,
               {{"stream_id", config_.stream_id},
                {"deformer", std::string(pipeline_->backend())},
                {"mesh", model_.source}});
  metrics_.set("lungstream_server_vertices", model_.vertex_count());
  metrics_.set("lungstream_server_rate_hz", config_.rate_hz);
  if (config_.metrics_port != 0) {
    MetricsEndpoint::Options http;
    http.address = config_.metrics_address;
    http.port = config_.metrics_port;
    auto endpoint = MetricsEndpoint::start(http, [this] { return metrics_.exposition(); });
    if (!endpoint) return report(endpoint.error());
    endpoint_ = std::move(endpoint).value();
    spdlog::info("metrics at http://{}:{}/metrics", config_.metrics_address, endpoint_->port());
  }

  stats_.stream_id = config_.stream_id;
  stats_.deformer = std::string(pipeline_->backend());
  stats_.mesh = model_.source;
  stats_.vertices = model_.vertex_count();
  stats_.triangles = model_.triangle_count();
  stats_.rate_hz = config_.rate_hz;
  stats_.keyframe_interval_frames = config_.keyframe_interval_frames();

  StreamDescription description;
  description.stream_id = config_.stream_id;
  description.frame_rate_hz = config_.rate_hz;
  description.keyframe_interval_frames = config_.keyframe_interval_frames();
  description.breathing = control_->breathing();
  description.stream_start_time_ns = system_now_ns();
  auto info = describe_stream(model_, description);
  if (!info) return report(info.error());
  info_ = std::move(info).value();
  if (auto status = publisher_->publish_stream_info(info_); !status) return report(status.error());
  spdlog::info(
      "stream {}: StreamInfo published ({} vertices, {} triangles, {} fiducials, {} Hz, "
      "keyframe every {} frames, codec basis {})",
      config_.stream_id, info_.vertex_count(), info_.triangle_count(), info_.fiducials_size(),
      config_.rate_hz, config_.keyframe_interval_frames(),
      info_.codec().basis().empty() ? "none"
                                    : fmt::format("{} bytes", info_.codec().basis().size()));
  return program::kExitOk;
}

void Server::handle_control() {
  publisher_->take_control([this](const dds::EnvelopeView& e) {
    control_->handle(e.stream_id, e.protocol_version, e.payload);
  });
  control_->flush_log();
}

void Server::apply_breathing_changes(std::uint64_t slot) {
  const std::optional<Breathing> change = control_->take_breathing_change();
  if (!change) return;
  if (auto status = pipeline_->set_patient(change->patient, scheduler_->time_s(slot)); !status) {
    // check_patient accepted it a moment ago; this would be our own bug.
    spdlog::error("breathing change not applied: {}", status.error().message);
    return;
  }
  set_breathing(info_, *change);
  if (auto status = publisher_->publish_stream_info(info_); !status)
    spdlog::warn("StreamInfo with the new breathing not published: {}", status.error().message);
  const pv::BreathingPattern& p = change->patient.pattern;
  spdlog::info(
      "breathing changed by a client: {} breaths/min, I:E {}:{}, TV {} ml{}; StreamInfo "
      "republished, keyframe forced",
      p.breaths_per_min, p.inspiratory_ratio, p.expiratory_ratio, change->patient.pv.tidal_ml,
      change->preset.empty() ? "" : ", preset " + change->preset);
  keyframe_pending_ = true;
}

void Server::produce_frame(std::uint64_t slot, Clock::time_point frame_start) {
  // A frame's CPU time starts with any work started ahead for it.
  const double cpu_start = ahead_cpu_start_ms_.value_or(process_cpu_ms());
  ahead_cpu_start_ms_.reset();
  handle_control();
  apply_breathing_changes(slot);
  const bool requested = control_->take_keyframe_request();
  const bool scheduled =
      next_seq_ == 1 || slot - last_keyframe_slot_ >= config_.keyframe_interval_frames();
  const bool keyframe = scheduled || requested || keyframe_pending_;

  auto produced = pipeline_->produce(next_seq_, scheduler_->time_s(slot), keyframe);
  if (!produced)
    throw std::runtime_error("frame " + std::to_string(next_seq_) + ": " +
                             produced.error().message);
  const auto publish_start = Clock::now();
  auto bytes = publisher_->publish_frame(produced->frame);
  const auto publish_end = Clock::now();

  if (!bytes) {
    ++stats_.publish_errors;
    metrics_.add("lungstream_server_publish_errors_total", 1);
    // The clients did not get this frame: the next one must not need it.
    pipeline_->drop_reference();
    keyframe_pending_ = true;
    if (publish_end - last_publish_error_log_ > std::chrono::seconds(1)) {
      spdlog::warn("frame {} not published ({} write errors in all): {}", next_seq_,
                   stats_.publish_errors, bytes.error().message);
      last_publish_error_log_ = publish_end;
    }
  } else {
    keyframe_pending_ = false;
    const bool is_key = produced->frame.kind() == v1::FRAME_KIND_KEYFRAME;
    ++stats_.frames_published;
    stats_.bytes_published += *bytes;
    ++interval_.frames;
    interval_.bytes += *bytes;
    metrics_.add("lungstream_server_frames_published_total", 1);
    metrics_.add("lungstream_server_bytes_published_total", static_cast<double>(*bytes));
    if (is_key) {
      ++stats_.keyframes;
      ++interval_.keyframes;
      stats_.keyframe_bytes += *bytes;
      last_keyframe_slot_ = slot;
      metrics_.add("lungstream_server_keyframes_total", 1);
      if (!scheduled) {
        ++stats_.forced_keyframes;
        metrics_.add("lungstream_server_forced_keyframes_total", 1);
      }
    }
  }
  ++next_seq_;

  const StageTimes& t = produced->times;
  const double stage_ms[5] = {t.deform_ms, t.quantize_ms, t.encode_ms,
                              ms_between(publish_start, publish_end),
                              ms_between(frame_start, publish_end)};
  LatencyHistogram* histograms[5] = {&stats_.deform_ms, &stats_.quantize_ms, &stats_.encode_ms,
                                     &stats_.publish_ms, &stats_.total_ms};
  stats_.cpu_ms.add(process_cpu_ms() - cpu_start);
  for (int i = 0; i < 5; ++i) {
    histograms[i]->add(stage_ms[i]);
    interval_.stage_ms[i] += stage_ms[i];
    metrics_.add("lungstream_server_stage_seconds_total", stage_ms[i] / 1000.0,
                 {{"stage", kStages[i]}});
  }
}

void Server::update_metrics() {
  const MatchedReaders readers = publisher_->matched_readers();
  stats_.matched_readers = readers;
  metrics_.set("lungstream_server_matched_readers", readers.stream,
               {{"topic", std::string(proto::kStreamTopic.name)}});
  metrics_.set("lungstream_server_matched_readers", readers.keyframe,
               {{"topic", std::string(proto::kKeyframeTopic.name)}});
  metrics_.set("lungstream_server_matched_readers", readers.frame,
               {{"topic", std::string(proto::kFrameTopic.name)}});
  const ControlCounters& c = control_->counters();
  metrics_.set("lungstream_server_control_messages_total", static_cast<double>(c.received));
  metrics_.set("lungstream_server_control_messages_rejected_total",
               static_cast<double>(c.rejected));
  metrics_.set("lungstream_server_keyframe_requests_total",
               static_cast<double>(c.keyframe_requests));
  metrics_.set("lungstream_server_breathing_changes_total",
               static_cast<double>(c.breathing_changes));
  metrics_.set("lungstream_server_frames_skipped_total",
               static_cast<double>(scheduler_->skipped()));
}

void Server::log_interval(Clock::time_point now) {
  const double seconds = ms_between(interval_start_, now) / 1000.0;
  const double frames = interval_.frames == 0 ? 1.0 : static_cast<double>(interval_.frames);
  const double bytes_per_s = seconds > 0 ? static_cast<double>(interval_.bytes) / seconds : 0.0;
  metrics_.set("lungstream_server_bytes_per_second", bytes_per_s);
  for (int i = 0; i < 5; ++i)
    metrics_.set("lungstream_server_stage_mean_ms", interval_.stage_ms[i] / frames,
                 {{"stage", kStages[i]}});
  const MatchedReaders& r = stats_.matched_readers;
  spdlog::info(
      "metrics: {} frames in {:.1f} s ({} keyframes; {} in all, {} forced, {} skipped), "
      "ms/frame deform {:.2f} quantize {:.2f} encode {:.2f} publish {:.2f} total {:.2f}, "
      "{:.2f} MB/s, readers stream {} keyframe {} frame {}, control rejected {}",
      interval_.frames, seconds, interval_.keyframes, stats_.frames_published,
      stats_.forced_keyframes, scheduler_->skipped(), interval_.stage_ms[0] / frames,
      interval_.stage_ms[1] / frames, interval_.stage_ms[2] / frames,
      interval_.stage_ms[3] / frames, interval_.stage_ms[4] / frames, bytes_per_s / 1e6, r.stream,
      r.keyframe, r.frame, control_->counters().rejected);
  interval_ = {};
  interval_start_ = now;
}

int Server::loop() {
  const std::uint64_t end_slot =
      config_.duration_s > 0
          ? static_cast<std::uint64_t>(std::ceil(config_.duration_s * config_.rate_hz))
          : std::numeric_limits<std::uint64_t>::max();
  const auto metrics_every = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.metrics_interval_s));
  run_start_ = interval_start_ = Clock::now();
  scheduler_.emplace(run_start_, config_.rate_hz);
  spdlog::info("streaming {} at {} Hz{}", config_.stream_id, config_.rate_hz,
               config_.duration_s > 0 ? fmt::format(" for {} s", config_.duration_s)
                                      : std::string(" until SIGINT or SIGTERM"));
  while (scheduler_->slot() < end_slot) {
    if (!stop_.sleep_until(scheduler_->due())) break;
    const std::uint64_t slot = scheduler_->slot();
    const Clock::time_point start = Clock::now();
    if (previous_slot_) {
      const double expected_ms =
          static_cast<double>(slot - *previous_slot_) * 1000.0 / config_.rate_hz;
      stats_.frame_interval_jitter_ms.add(
          std::abs(ms_between(previous_start_, start) - expected_ms));
    }
    previous_slot_ = slot;
    previous_start_ = start;

    produce_frame(slot, start);
    update_metrics();
    const Clock::time_point done = Clock::now();
    if (done - interval_start_ >= metrics_every) log_interval(done);
    scheduler_->advance(done);
    // The GPU deforms the next slot's frame while the loop sleeps until it
    // (the slot after any skipped ones, so skips waste no GPU work). If that
    // fails, produce() deforms the frame itself and reports what is wrong.
    if (scheduler_->slot() < end_slot) {
      if (pipeline_->gpu_quantizes()) ahead_cpu_start_ms_ = process_cpu_ms();
      if (auto started = pipeline_->start_ahead(scheduler_->time_s(scheduler_->slot())); !started)
        spdlog::warn("frame {}: GPU not started ahead: {}", next_seq_, started.error().message);
    }
  }
  return program::kExitOk;
}

int Server::finish() {
  const Clock::time_point now = Clock::now();
  if (scheduler_) {
    update_metrics();
    if (interval_.frames > 0) log_interval(now);
    stats_.frames_skipped = scheduler_->skipped();
    stats_.duration_s = ms_between(run_start_, now) / 1000.0;
  }
  if (control_) {
    // Count what arrived since the last frame too, so the stats see every
    // control message delivered before the stop.
    handle_control();
    control_->flush_log(now, /*force=*/true);
    stats_.control = control_->counters();
  }
  const int signal = stop_.signal_number();
  spdlog::info(
      "stopped ({}): {} frames published ({} keyframes, {} forced), {} skipped, {} write "
      "errors, {} control messages rejected",
      signal == SIGTERM   ? "SIGTERM"
      : signal == SIGINT  ? "SIGINT"
      : stop_.requested() ? "stop requested"
                          : "duration reached",
      stats_.frames_published, stats_.keyframes, stats_.forced_keyframes, stats_.frames_skipped,
      stats_.publish_errors, stats_.control.rejected);
  if (!config_.stats_json.empty()) {
    if (auto status = write_stats_json(stats_, config_.stats_json); !status)
      return report(status.error());
    spdlog::info("statistics written to {}", config_.stats_json);
  }
  return program::kExitOk;
}

int Server::run() {
  if (const int code = setup(); code != program::kExitOk) return code;
  // A stop during the (possibly long) setup ends the run before the first frame.
  if (!stop_.requested()) {
    if (const int code = loop(); code != program::kExitOk) return code;
  }
  return finish();
}

}  // namespace

int run_server(const ServerConfig& config, StopSignal& stop) {
  Server server(config, stop);
  return server.run();
}

}  // namespace lungstream::server
