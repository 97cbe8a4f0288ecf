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
#include "control_receiver.h"
#include "participant_audit.h"
#include "frame_pipeline.h"
#include "http_endpoint.h"
#include "keyframe_policy.h"
#include "live_source.h"
#include "readiness.h"
#include "lungstream/program/program.h"
#include "run_stats.h"
#include "scheduler.h"
#include "server_stats.h"
#include "status_board.h"
#include "time_responder.h"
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

class Server {
 public:
  Server(const ServerConfig& config, StopSignal& stop) : config_(config), stop_(stop) {}
  int run();

 private:
  int setup();
  int loop();
  void produce_frame(std::uint64_t slot, Clock::time_point frame_start);
  void apply_breathing_changes(std::uint64_t slot);
  void publish_breathing_estimates();
  void observe();
  int finish();

  const ServerConfig& config_;
  StopSignal& stop_;
  StreamModel model_;
  std::unique_ptr<FramePipeline> pipeline_;
  std::optional<StreamPublisher> publisher_;
  std::optional<ServerStats> stats_;
  Readiness readiness_;
  std::unique_ptr<MetricsEndpoint> endpoint_;
  std::unique_ptr<ControlHandler> control_;
  std::unique_ptr<StatusBoard> status_;
  std::unique_ptr<ControlReceiver> receiver_;
  std::unique_ptr<TimeResponder> time_;
  Clock::time_point clients_observed_{};
  std::unique_ptr<ParticipantAudit> audit_;  // with --security only
  std::optional<KeyframePolicy> keyframes_;
  std::unique_ptr<LiveSource> live_;  // --breathing replay:FILE or dds
  std::optional<pv::BreathingSample> live_breath_;  // the last frame's, for start_ahead
  std::chrono::steady_clock::time_point estimates_published_{};
  v1::StreamInfo info_;
  std::optional<FrameScheduler> scheduler_;
  Clock::time_point run_start_{}, interval_start_{};
  std::int64_t first_slot_ns_ = 0;  // server clock of slot 0

  std::uint64_t next_seq_ = 1;
  std::optional<std::uint64_t> previous_slot_;
  Clock::time_point previous_start_{};
  // Process CPU time when the next frame was submitted ahead of its slot.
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
  model_options.fiducials_csv = config_.fiducials_csv;
  auto model = build_stream_model(model_options);
  if (!model) return report(model.error());
  model_ = std::move(model).value();

  deform::DeformerOptions deformer;
  deformer.backend = config_.deformer;
  deformer.threads = config_.threads;
  deformer.gpu = config_.gpu;
  auto pipeline = FramePipeline::create(model_, deformer, config_.stream_id, config_.patient);
  if (!pipeline) return report(pipeline.error());
  pipeline_ = std::move(pipeline).value();

  auto publisher = StreamPublisher::create({config_.stream_id, config_.domain, config_.dds_config,
                                            config_.security_dir, config_.frame_history});
  if (!publisher) return report(publisher.error());
  publisher_.emplace(std::move(publisher).value());

  ControlLimits limits;
  limits.breathing_interval = std::chrono::milliseconds(
      static_cast<std::int64_t>(std::llround(config_.breathing_change_interval_s * 1000)));
  control_ = std::make_unique<ControlHandler>(
      config_.stream_id, config_.allow_breathing_changes,
      Breathing{config_.patient, config_.preset},
      [this](const Breathing& b) { return pipeline_->check_patient(b.patient); }, limits);
  status_ = std::make_unique<StatusBoard>(config_.stream_id);
  auto receiver =
      ControlReceiver::start(publisher_->participant(), config_.stream_id, *control_, *status_);
  if (!receiver) return report(receiver.error());
  receiver_ = std::move(receiver).value();
  auto responder = TimeResponder::start(publisher_->participant(), config_.stream_id);
  if (!responder) return report(responder.error());
  time_ = std::move(responder).value();
  if (!config_.security_dir.empty()) {
    auto audit = ParticipantAudit::start(publisher_->participant());
    if (!audit) return report(audit.error());
    audit_ = std::move(audit).value();
  }

  if (config_.breathing_source != BreathingSourceKind::model) {
    auto live = LiveSource::create(config_, publisher_->participant(), *model_.model);
    if (!live) return report(live.error());
    live_ = std::move(live).value();
  }

  RunStats identity;
  identity.stream_id = config_.stream_id;
  identity.deformer = std::string(pipeline_->backend());
  identity.mesh = model_.source;
  identity.vertices = model_.vertex_count();
  identity.triangles = model_.triangle_count();
  identity.rate_hz = config_.rate_hz;
  identity.keyframe_interval_frames = config_.keyframe_interval_frames();
  stats_.emplace(std::move(identity));
  keyframes_.emplace(config_.keyframe_interval_frames());
  if (config_.metrics_port != 0) {
    MetricsEndpoint::Options http;
    http.address = config_.metrics_address;
    http.port = config_.metrics_port;
    // The endpoint calls this on its one thread. At most ten expositions a
    // second: a scrape flood cannot hold the registry's lock, which the
    // frame loop takes to update its counts, more often than that.
    auto body = [this, cached = std::string(), made = Clock::time_point{}]() mutable {
      const Clock::time_point now = Clock::now();
      if (cached.empty() || now - made >= std::chrono::milliseconds(100)) {
        cached = stats_->metrics().exposition();
        made = now;
      }
      return cached;
    };
    auto not_ready = [this] { return readiness_.not_ready_reason(Clock::now()); };
    auto endpoint = MetricsEndpoint::start(http, std::move(body), std::move(not_ready));
    if (!endpoint) return report(endpoint.error());
    endpoint_ = std::move(endpoint).value();
    spdlog::info("metrics at http://{}:{}/metrics", config_.metrics_address, endpoint_->port());
    if (!is_loopback_address(config_.metrics_address))
      spdlog::warn(
          "the metrics endpoint listens on {}, not loopback: anyone who can reach it reads the "
          "stream's metrics (use a firewall, or --metrics-address 127.0.0.1)",
          config_.metrics_address);
  }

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
      "republished (at most once per {} s, the newest change wins), keyframe forced",
      p.breaths_per_min, p.inspiratory_ratio, p.expiratory_ratio, change->patient.pv.tidal_ml,
      change->preset.empty() ? "" : ", preset " + change->preset,
      config_.breathing_change_interval_s);
  keyframes_->force();
}

void Server::produce_frame(std::uint64_t slot, Clock::time_point frame_start) {
  // A frame's CPU time starts when it was submitted ahead of its slot.
  const double cpu_start = ahead_cpu_start_ms_.value_or(process_cpu_ms());
  ahead_cpu_start_ms_.reset();
  apply_breathing_changes(slot);
  if (control_->take_keyframe_request()) keyframes_->request();
  const KeyframePolicy::Reason reason = keyframes_->decide(slot);

  FrameSlot frame_slot;
  frame_slot.seq = next_seq_;
  frame_slot.time_s = scheduler_->time_s(slot);
  frame_slot.depicts_time_ns = first_slot_ns_ + scheduler_->since_start(slot).count();
  frame_slot.keyframe = is_keyframe(reason);
  std::optional<Clock::time_point> sample_arrived;
  if (live_) {
    const DepictedBreath depicted = live_->next(frame_slot.depicts_time_ns);
    frame_slot.breath = live_breath_ = depicted.sample;
    frame_slot.depicts_time_ns = depicted.depicts_time_ns;
    sample_arrived = depicted.new_sample_arrived;
  }
  auto produced = pipeline_->produce(frame_slot);
  if (!produced)
    throw std::runtime_error("frame " + std::to_string(next_seq_) + ": " +
                             produced.error().message);
  const auto publish_start = Clock::now();
  produced->frame.set_server_time_ns(system_now_ns());
  auto bytes = publisher_->publish_frame(produced->frame);
  const auto publish_end = Clock::now();
  ++next_seq_;

  if (!bytes) {
    stats_->publish_failed();
    keyframes_->failed();
    if (publish_end - last_publish_error_log_ > std::chrono::seconds(1)) {
      spdlog::warn("frame {} not published ({} write errors in all): {}", frame_slot.seq,
                   stats_->counts().publish_errors, bytes.error().message);
      last_publish_error_log_ = publish_end;
    }
    return;
  }
  keyframes_->published(slot, reason);
  const StageTimes& t = produced->times;
  ServerStats::PublishedFrame published;
  published.bytes = *bytes;
  published.keyframe = is_keyframe(reason);
  published.outside_schedule = outside_schedule(reason);
  published.deform_ms = t.deform_ms;
  published.quantize_ms = t.quantize_ms;
  published.encode_ms = t.encode_ms;
  published.publish_ms = ms_between(publish_start, publish_end);
  published.total_ms = ms_between(frame_start, publish_end);
  published.cpu_ms = process_cpu_ms() - cpu_start;
  stats_->frame_published(published);
  readiness_.frame_published(publish_end);
  if (sample_arrived) stats_->sample_published(ms_between(*sample_arrived, publish_end));
  if (live_ && live_->take_new_breath()) publish_breathing_estimates();
}

// StreamInfo carries the online estimates, republished at most every 10 s:
// it is large (the topology), and every client reads it again.
void Server::publish_breathing_estimates() {
  const auto now = Clock::now();
  if (now - estimates_published_ < std::chrono::seconds(10)) return;
  const pv::BreathEstimates e = live_->estimates();
  if (e.breaths == 0) return;
  estimates_published_ = now;
  set_breathing(info_, Breathing{estimated_patient(live_->patient(), e), ""});
  if (const std::optional<PatientShape>& shape = live_->fitted_shape())
    info_.mutable_breathing()->set_pv_fit_rms_ml(shape->rms_ml);
  if (auto status = publisher_->publish_stream_info(info_); !status)
    spdlog::warn("StreamInfo with the estimated breathing not published: {}",
                 status.error().message);
  keyframes_->force();
}

void Server::observe() {
  if (live_) stats_->breathing_observed(live_->stats());
  stats_->observe(publisher_->matched_readers(), control_->counters(), status_->summary(),
                  receiver_->refusals(), scheduler_->skipped());
  stats_->time_observed(time_->counters());
  // The per-client list once a second: clients report at 1 Hz.
  if (const auto now = Clock::now(); now - clients_observed_ >= std::chrono::seconds(1)) {
    clients_observed_ = now;
    stats_->clients_observed(status_->clients());
  }
  if (endpoint_) stats_->http_observed(endpoint_->counters());
  if (audit_) stats_->participants_observed(audit_->counts());
}

int Server::loop() {
  const std::uint64_t end_slot =
      config_.duration_s > 0
          ? static_cast<std::uint64_t>(std::ceil(config_.duration_s * config_.rate_hz))
          : std::numeric_limits<std::uint64_t>::max();
  const auto metrics_every = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.metrics_interval_s));
  run_start_ = interval_start_ = Clock::now();
  first_slot_ns_ = system_now_ns();
  scheduler_.emplace(run_start_, config_.rate_hz);
  if (live_) live_->start(first_slot_ns_);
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
      stats_->frame_started(std::abs(ms_between(previous_start_, start) - expected_ms));
    }
    previous_slot_ = slot;
    previous_start_ = start;

    produce_frame(slot, start);
    observe();
    const Clock::time_point done = Clock::now();
    if (done - interval_start_ >= metrics_every) {
      spdlog::info("{}", stats_->interval_line(done));
      interval_start_ = done;
    }
    scheduler_->advance(done);
    // The deformer may work on the next slot's frame while the loop sleeps
    // until it (the slot after any skipped ones, so skips waste no work). If
    // that fails, produce() submits the frame itself and reports what is wrong.
    if (scheduler_->slot() < end_slot) {
      ahead_cpu_start_ms_ = process_cpu_ms();
      auto started = live_breath_ ? pipeline_->start_ahead(*live_breath_)
                                  : pipeline_->start_ahead(scheduler_->time_s(scheduler_->slot()));
      if (!started)
        spdlog::warn("frame {}: not submitted ahead: {}", next_seq_, started.error().message);
    }
  }
  return program::kExitOk;
}

int Server::finish() {
  const Clock::time_point now = Clock::now();
  if (control_) {
    // Count what arrived since the last frame too, so the stats see every
    // control message delivered before the stop.
    if (receiver_) receiver_->stop();
    if (time_) time_->stop();
    control_->flush_log(now, /*force=*/true);
  }
  if (!stats_) return program::kExitOk;
  double duration_s = 0.0;
  if (scheduler_) {
    observe();
    if (stats_->frames_this_interval() > 0) spdlog::info("{}", stats_->interval_line(now));
    duration_s = ms_between(run_start_, now) / 1000.0;
  }
  RunStats totals = stats_->totals(duration_s);
  if (control_) totals.control_clients = control_->clients();
  if (status_) totals.clients = status_->clients();
  const int signal = stop_.signal_number();
  spdlog::info(
      "stopped ({}): {} frames published ({} keyframes, {} forced), {} skipped, {} write "
      "errors, {} control messages rejected",
      signal == SIGTERM   ? "SIGTERM"
      : signal == SIGINT  ? "SIGINT"
      : stop_.requested() ? "stop requested"
                          : "duration reached",
      totals.frames_published, totals.keyframes, totals.forced_keyframes, totals.frames_skipped,
      totals.publish_errors, totals.control.rejected);
  if (!config_.stats_json.empty()) {
    if (auto status = write_stats_json(totals, config_.stats_json); !status)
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
