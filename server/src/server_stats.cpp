#include "server_stats.h"

#include <fmt/format.h>

#include "lungstream/proto/proto.h"

namespace lungstream::server {
namespace {

using T = MetricsRegistry::Type;
constexpr const char* kStages[] = {"deform", "quantize", "encode", "publish", "total"};

void declare_metrics(MetricsRegistry& m) {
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
  m.declare("lungstream_server_breathing_changes_total", T::counter,
            "Breathing changes accepted (applied at most once per interval, the newest winning)");
  m.declare("lungstream_server_breathing_changes_applied_total", T::counter,
            "Breathing changes applied (each republishes StreamInfo)");
  m.declare("lungstream_server_control_refused_total", T::counter,
            "Control messages refused, by reason (part of the rejected total)");
  m.declare("lungstream_server_control_clients", T::gauge,
            "Clients in the control table (bounded; the least recently seen evicted)");
  m.declare("lungstream_server_control_clients_evicted_total", T::counter,
            "Control clients evicted from the table by newer ones");
  m.declare("lungstream_server_dds_samples_dropped_total", T::counter,
            "Client-to-server samples Cyclone dropped before the server saw them, by reason");
  m.declare("lungstream_server_status_messages_total", T::counter,
            "ClientStatus messages received for this stream");
  m.declare("lungstream_server_status_messages_rejected_total", T::counter,
            "ClientStatus messages rejected (malformed, wrong version, no client id)");
  m.declare("lungstream_server_clients_reporting", T::gauge,
            "Clients whose status arrived in the last 10 s");
  m.declare("lungstream_server_client_presentation_delay_ms_max", T::gauge,
            "Worst presentation delay the reporting clients state");
  m.declare("lungstream_server_client_checksum_failures", T::gauge,
            "Checksum failures the reporting clients state, summed");
  m.declare("lungstream_server_time_requests_total", T::counter,
            "Time requests for this stream, by outcome (replied, rate_limited, rejected)");
  m.declare("lungstream_server_client_clock_offset_ms", T::gauge,
            "Each reporting client's estimate of the server's clock minus its own");
  m.declare("lungstream_server_client_clock_uncertainty_ms", T::gauge,
            "Each reporting client's clock estimate uncertainty (-1: none yet)");
  m.declare("lungstream_server_client_presentation_delay_ms", T::gauge,
            "Each reporting client's playout delay");
  m.declare("lungstream_server_client_late_frames", T::gauge,
            "Each reporting client's display times whose next frame was late");
  m.declare("lungstream_server_http_responses_total", T::counter,
            "Responses of the metrics endpoint, errors included");
  m.declare("lungstream_server_http_refused_total", T::counter,
            "Metrics endpoint connections refused or cut, by reason");
  m.declare("lungstream_server_participants_total", T::counter,
            "With DDS Security: remote participants that authenticated or were refused");
  m.declare("lungstream_server_breath_samples_total", T::counter,
            "Breath samples that reached the server from the live source");
  m.declare("lungstream_server_breath_samples_rejected_total", T::counter,
            "Breath samples refused, by reason");
  m.declare("lungstream_server_breath_samples_dropped_total", T::counter,
            "Breath samples dropped, by reason (queue: a flood overran the bounded queue)");
  m.declare("lungstream_server_breaths_total", T::counter, "Whole breaths the tracker detected");
  m.declare("lungstream_server_breath_dropouts_total", T::counter,
            "Hand-overs to the model after the live source fell silent");
  m.declare("lungstream_server_breathing_live", T::gauge,
            "1 while the lung follows the live source, 0 while the model carries it");
  m.declare("lungstream_server_breathing_estimate", T::gauge,
            "The last breath's estimates: tidal_ml, rate_bpm, ie_ratio; and the PV shape "
            "fitted to the last breaths: pv_weight1.., pv_steps, pv_fit_rms_ml");
  m.declare("lungstream_server_breathing_fits_total", T::counter,
            "PV shape fits to the followed breaths, by outcome (fitted, failed)");
  m.declare("lungstream_server_breath_sample_to_publish_ms", T::gauge,
            "From a breath sample's arrival to the publication of its frame: p50, p99, max");
  m.declare("lungstream_server_breath_prediction_error_ml", T::gauge,
            "|predicted - measured volume| of past frames (--predict-ms): p50, p99, max");
  m.declare("lungstream_server_vertices", T::gauge, "Vertices of the streamed mesh");
  m.declare("lungstream_server_rate_hz", T::gauge, "Configured frame rate");
}

double as_double(std::uint64_t n) { return static_cast<double>(n); }

}  // namespace

ServerStats::ServerStats(RunStats identity) {
  stats_.stream_id = std::move(identity.stream_id);
  stats_.deformer = std::move(identity.deformer);
  stats_.mesh = std::move(identity.mesh);
  stats_.vertices = identity.vertices;
  stats_.triangles = identity.triangles;
  stats_.rate_hz = identity.rate_hz;
  stats_.keyframe_interval_frames = identity.keyframe_interval_frames;
  declare_metrics(metrics_);
  metrics_.set("lungstream_server_info", 1,
               {{"stream_id", stats_.stream_id}, {"deformer", stats_.deformer}, {"mesh", stats_.mesh}});
  metrics_.set("lungstream_server_vertices", stats_.vertices);
  metrics_.set("lungstream_server_rate_hz", stats_.rate_hz);
  export_counts();
}

void ServerStats::frame_published(const PublishedFrame& f) {
  ++stats_.frames_published;
  stats_.bytes_published += f.bytes;
  if (f.keyframe) {
    ++stats_.keyframes;
    stats_.keyframe_bytes += f.bytes;
    if (f.outside_schedule) ++stats_.forced_keyframes;
  }
  stats_.deform_ms.add(f.deform_ms);
  stats_.quantize_ms.add(f.quantize_ms);
  stats_.encode_ms.add(f.encode_ms);
  stats_.publish_ms.add(f.publish_ms);
  stats_.total_ms.add(f.total_ms);
  stats_.cpu_ms.add(f.cpu_ms);
  export_counts();
}

void ServerStats::publish_failed() {
  ++stats_.publish_errors;
  export_counts();
}

void ServerStats::frame_started(double jitter_ms) { stats_.frame_interval_jitter_ms.add(jitter_ms); }

void ServerStats::observe(const MatchedReaders& readers, const ControlCounters& control,
                          const StatusSummary& status, const DdsRefusals& dds,
                          std::uint64_t frames_skipped) {
  stats_.matched_readers = readers;
  stats_.control = control;
  stats_.status = status;
  stats_.dds = dds;
  stats_.frames_skipped = frames_skipped;
  export_counts();
}

ServerStats::Mark ServerStats::mark() const {
  return {stats_.frames_published,
          stats_.keyframes,
          stats_.bytes_published,
          {stats_.deform_ms.sum(), stats_.quantize_ms.sum(), stats_.encode_ms.sum(),
           stats_.publish_ms.sum(), stats_.total_ms.sum()}};
}

void ServerStats::export_counts() {
  MetricsRegistry& m = metrics_;
  const RunStats& s = stats_;
  m.set("lungstream_server_frames_published_total", as_double(s.frames_published));
  m.set("lungstream_server_keyframes_total", as_double(s.keyframes));
  m.set("lungstream_server_forced_keyframes_total", as_double(s.forced_keyframes));
  m.set("lungstream_server_frames_skipped_total", as_double(s.frames_skipped));
  m.set("lungstream_server_publish_errors_total", as_double(s.publish_errors));
  m.set("lungstream_server_bytes_published_total", as_double(s.bytes_published));
  const Mark now = mark();
  for (int i = 0; i < 5; ++i)
    m.set("lungstream_server_stage_seconds_total", now.stage_ms[i] / 1000.0,
          {{"stage", kStages[i]}});
  m.set("lungstream_server_matched_readers", s.matched_readers.stream,
        {{"topic", std::string(proto::kStreamTopic.name)}});
  m.set("lungstream_server_matched_readers", s.matched_readers.keyframe,
        {{"topic", std::string(proto::kKeyframeTopic.name)}});
  m.set("lungstream_server_matched_readers", s.matched_readers.frame,
        {{"topic", std::string(proto::kFrameTopic.name)}});
  m.set("lungstream_server_control_messages_total", as_double(s.control.received));
  m.set("lungstream_server_control_messages_rejected_total", as_double(s.control.rejected));
  m.set("lungstream_server_keyframe_requests_total", as_double(s.control.keyframe_requests));
  m.set("lungstream_server_breathing_changes_total", as_double(s.control.breathing_changes));
  m.set("lungstream_server_breathing_changes_applied_total", as_double(s.control.breathing_applied));
  const std::pair<const char*, std::uint64_t> refused[] = {
      {"rate_limited", s.control.rate_limited},
      {"total_rate_limited", s.control.total_rate_limited},
      {"duplicate", s.control.duplicates},
      {"breathing_on_control", s.control.breathing_on_control},
      {"breathing_not_allowed", s.control.breathing_refused}};
  for (const auto& [reason, count] : refused)
    m.set("lungstream_server_control_refused_total", as_double(count), {{"reason", reason}});
  m.set("lungstream_server_control_clients", as_double(s.control.clients));
  m.set("lungstream_server_control_clients_evicted_total", as_double(s.control.clients_evicted));
  const std::pair<const char*, std::uint64_t> dropped[] = {
      {"other_stream", s.dds.other_streams}, {"rejected", s.dds.rejected}, {"lost", s.dds.lost},
      {"unseen", s.dds.unseen}};
  for (const auto& [reason, count] : dropped)
    m.set("lungstream_server_dds_samples_dropped_total", as_double(count), {{"reason", reason}});
  m.set("lungstream_server_status_messages_total", as_double(s.status.received));
  m.set("lungstream_server_status_messages_rejected_total", as_double(s.status.rejected));
  m.set("lungstream_server_clients_reporting", as_double(s.status.clients_reporting));
  m.set("lungstream_server_client_presentation_delay_ms_max", s.status.presentation_delay_ms_max);
  m.set("lungstream_server_client_checksum_failures", as_double(s.status.checksum_failures));
}

void ServerStats::time_observed(const TimeCounters& time) {
  stats_.time = time;
  const std::pair<const char*, std::uint64_t> outcomes[] = {
      {"replied", time.replied}, {"rate_limited", time.rate_limited}, {"rejected", time.rejected}};
  for (const auto& [outcome, count] : outcomes)
    metrics_.set("lungstream_server_time_requests_total", as_double(count),
                 {{"outcome", outcome}});
}

void ServerStats::clients_observed(std::vector<ClientPresentation> clients) {
  using Series = std::vector<std::pair<MetricsRegistry::Labels, double>>;
  Series offset, uncertainty, delay, late;
  for (const ClientPresentation& c : clients) {
    const MetricsRegistry::Labels id{{"client_id", c.client_id}};
    offset.emplace_back(id, c.clock_offset_ms);
    uncertainty.emplace_back(id, c.clock_uncertainty_ms);
    delay.emplace_back(id, c.presentation_delay_ms);
    late.emplace_back(id, as_double(c.late_frames));
  }
  metrics_.set_all("lungstream_server_client_clock_offset_ms", offset);
  metrics_.set_all("lungstream_server_client_clock_uncertainty_ms", uncertainty);
  metrics_.set_all("lungstream_server_client_presentation_delay_ms", delay);
  metrics_.set_all("lungstream_server_client_late_frames", late);
  stats_.clients = std::move(clients);
}

void ServerStats::participants_observed(const ParticipantCounts& participants) {
  stats_.participants = participants;
  const std::pair<const char*, std::uint64_t> outcomes[] = {
      {"authenticated", participants.authenticated}, {"refused", participants.refused}};
  for (const auto& [outcome, count] : outcomes)
    metrics_.set("lungstream_server_participants_total", as_double(count),
                 {{"outcome", outcome}});
}

void ServerStats::breathing_observed(const BreathingStats& b) {
  LatencyHistogram published = std::move(stats_.breathing.sample_to_publish_ms);
  stats_.breathing = b;
  stats_.breathing.sample_to_publish_ms = std::move(published);
  MetricsRegistry& m = metrics_;
  m.set("lungstream_server_breath_samples_total", as_double(b.samples_received));
  const std::pair<const char*, std::uint64_t> rejected[] = {
      {"not_finite", b.rejected.not_finite}, {"out_of_range", b.rejected.out_of_range},
      {"empty", b.rejected.empty},           {"backwards", b.rejected.backwards},
      {"duplicate", b.rejected.duplicate},   {"over_message_limit", b.over_message_limit},
      {"tracker", b.tracker_rejected}};
  for (const auto& [reason, count] : rejected)
    m.set("lungstream_server_breath_samples_rejected_total", as_double(count), {{"reason", reason}});
  m.set("lungstream_server_breath_samples_dropped_total", as_double(b.queue_dropped),
        {{"reason", "queue"}});
  m.set("lungstream_server_breath_samples_dropped_total", as_double(b.other_streams),
        {{"reason", "other_stream"}});
  m.set("lungstream_server_breaths_total", as_double(b.breaths_detected));
  m.set("lungstream_server_breath_dropouts_total", as_double(b.dropouts));
  m.set("lungstream_server_breathing_live", b.live ? 1.0 : 0.0);
  m.set("lungstream_server_breathing_estimate", b.tidal_ml_last, {{"value", "tidal_ml"}});
  m.set("lungstream_server_breathing_estimate", b.rate_bpm_last, {{"value", "rate_bpm"}});
  m.set("lungstream_server_breathing_estimate", b.ie_ratio_last, {{"value", "ie_ratio"}});
  for (std::size_t i = 0; i < b.fit_weights.size(); ++i)
    m.set("lungstream_server_breathing_estimate", b.fit_weights[i],
          {{"value", "pv_weight" + std::to_string(i + 1)}});
  if (!b.fit_weights.empty()) {
    m.set("lungstream_server_breathing_estimate", static_cast<double>(b.fit_steps), {{"value", "pv_steps"}});
    m.set("lungstream_server_breathing_estimate", b.fit_rms_ml, {{"value", "pv_fit_rms_ml"}});
  }
  m.set("lungstream_server_breathing_fits_total", as_double(b.fits), {{"outcome", "fitted"}});
  m.set("lungstream_server_breathing_fits_total", as_double(b.fits_failed), {{"outcome", "failed"}});
  const LatencyHistogram& p = b.prediction_error_ml;
  m.set("lungstream_server_breath_prediction_error_ml", p.percentile(0.5), {{"quantile", "0.5"}});
  m.set("lungstream_server_breath_prediction_error_ml", p.percentile(0.99), {{"quantile", "0.99"}});
  m.set("lungstream_server_breath_prediction_error_ml", p.max(), {{"quantile", "1"}});
}

void ServerStats::sample_published(double ms) {
  LatencyHistogram& h = stats_.breathing.sample_to_publish_ms;
  h.add(ms);
  metrics_.set("lungstream_server_breath_sample_to_publish_ms", h.percentile(0.5), {{"quantile", "0.5"}});
  metrics_.set("lungstream_server_breath_sample_to_publish_ms", h.percentile(0.99), {{"quantile", "0.99"}});
  metrics_.set("lungstream_server_breath_sample_to_publish_ms", h.max(), {{"quantile", "1"}});
}

void ServerStats::http_observed(const MetricsEndpoint::Counters& http) {
  stats_.http = http;
  metrics_.set("lungstream_server_http_responses_total", as_double(http.responses));
  const std::pair<const char*, std::uint64_t> refused[] = {
      {"too_many_connections", http.connections_refused},
      {"timeout", http.timeouts},
      {"oversized", http.oversized}};
  for (const auto& [reason, count] : refused)
    metrics_.set("lungstream_server_http_refused_total", as_double(count), {{"reason", reason}});
}

std::uint64_t ServerStats::frames_this_interval() const {
  return stats_.frames_published - interval_mark_.frames;
}

std::string ServerStats::interval_line(Clock::time_point now) {
  const Mark end = mark();
  const Mark& start = interval_mark_;
  const double seconds = std::chrono::duration<double>(now - interval_start_).count();
  const std::uint64_t frames = end.frames - start.frames;
  const double per = frames == 0 ? 1.0 : as_double(frames);
  const double bytes_per_s = seconds > 0 ? as_double(end.bytes - start.bytes) / seconds : 0.0;
  double mean_ms[5];
  for (int i = 0; i < 5; ++i) {
    mean_ms[i] = (end.stage_ms[i] - start.stage_ms[i]) / per;
    metrics_.set("lungstream_server_stage_mean_ms", mean_ms[i], {{"stage", kStages[i]}});
  }
  metrics_.set("lungstream_server_bytes_per_second", bytes_per_s);
  const RunStats& s = stats_;
  const MatchedReaders& r = s.matched_readers;
  std::string line = fmt::format(
      "metrics: {} frames in {:.1f} s ({} keyframes; {} in all, {} forced, {} skipped, {} write "
      "errors), ms/frame deform {:.2f} quantize {:.2f} encode {:.2f} publish {:.2f} total {:.2f}, "
      "{:.2f} MB/s, readers stream {} keyframe {} frame {}, control rejected {}",
      frames, seconds, end.keyframes - start.keyframes, s.frames_published, s.forced_keyframes,
      s.frames_skipped, s.publish_errors, mean_ms[0], mean_ms[1], mean_ms[2], mean_ms[3],
      mean_ms[4], bytes_per_s / 1e6, r.stream, r.keyframe, r.frame, s.control.rejected);
  interval_mark_ = end;
  interval_start_ = now;
  return line;
}

RunStats ServerStats::totals(double duration_s) const {
  RunStats out = stats_;
  out.duration_s = duration_s;
  return out;
}

}  // namespace lungstream::server
