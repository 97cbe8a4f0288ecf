#include "live_source.h"

#include <spdlog/spdlog.h>

namespace lungstream::server {
namespace {

// Four seconds of a 1 kHz sensor.
constexpr std::size_t kQueueCapacity = 4096;

}  // namespace

std::pair<double, double> reachable_volumes(const deform::DeformationModel& model, double frc_ml) {
  auto reaches = [&](double v) { return static_cast<bool>(model.scalar_for_breath(v, frc_ml)); };
  double low = frc_ml, high = frc_ml;
  while (low > 0.02 * frc_ml && reaches(low - 0.01 * frc_ml)) low -= 0.01 * frc_ml;
  while (high < 10 * frc_ml && reaches(high + 0.01 * frc_ml)) high += 0.01 * frc_ml;
  return {low, high};
}

Result<std::unique_ptr<LiveSource>> LiveSource::create(const ServerConfig& config,
                                                       const dds::Participant& participant,
                                                       const deform::DeformationModel& model) {
  std::unique_ptr<LiveSource> s(new LiveSource());
  if (config.breathing_source == BreathingSourceKind::replay) {
    auto replay = ReplayFeed::open(config.replay_file, config.replay_loop);
    if (!replay) return replay.error();
    s->replay_.emplace(std::move(replay).value());
    s->source_name_ = "replay";
    spdlog::info("breathing: replaying {} ({} samples over {:.1f} s{})", config.replay_file,
                 s->replay_->size(), s->replay_->duration_s(),
                 config.replay_loop ? ", looped" : "");
  } else {
    s->queue_ = std::make_unique<BreathQueue>(kQueueCapacity);
    auto receiver = BreathReceiver::start(participant, config.stream_id, *s->queue_);
    if (!receiver) return receiver.error();
    s->receiver_ = std::move(receiver).value();
    s->source_name_ = "dds";
    spdlog::info("breathing: following BreathSamples of stream {} on {}", config.stream_id,
                 proto::kBreathTopic.name);
  }
  LiveBreathingOptions& options = s->options_;
  options.patient = config.patient;
  options.dropout_s = config.dropout_s;
  options.predict_ms = config.predict_ms;
  std::tie(options.min_volume_ml, options.max_volume_ml) =
      reachable_volumes(model, config.patient.pv.frc_ml);
  s->live_ = std::make_unique<LiveBreathing>(options, 0);
  return s;
}

void LiveSource::start(std::int64_t start_ns) {
  live_ = std::make_unique<LiveBreathing>(options_, start_ns);
  if (replay_) replay_->start(start_ns);
}

DepictedBreath LiveSource::next(std::int64_t now_ns) {
  if (replay_) {
    replay_->due(now_ns, arrived_);
    replayed_ += arrived_.size();
  } else {
    queue_->drain(arrived_);
  }
  for (const TimedSample& sample : arrived_) live_->add(sample);
  return live_->depict(now_ns);
}

bool LiveSource::take_new_breath() {
  const std::uint64_t breaths = live_->tracker().counters().breaths;
  const bool fresh = breaths != breaths_seen_;
  breaths_seen_ = breaths;
  return fresh;
}

BreathingStats LiveSource::stats() const {
  BreathingStats out;
  out.source = source_name_;
  out.live = live_->following_signal();
  const LiveBreathingCounts& c = live_->counts();
  out.tracker_rejected = c.tracker_rejected;
  out.dropouts = c.dropouts;
  out.resumed = c.resumed;
  out.volume_clamped = c.clamped;
  if (replay_) {
    out.samples_received = replayed_;
    out.sensor_clock_offset_s = replay_->offset_s();
  } else {
    const BreathReceiverCounts r = receiver_->counts();
    out.samples_received = r.samples;
    out.rejected = r.rejected;
    out.over_message_limit = r.over_message_limit;
    out.messages_rejected = r.messages_rejected;
    out.other_streams = r.other_streams;
    out.queue_dropped = queue_->dropped();
    out.sensor_clock_offset_s = r.sensor_clock_offset_s;
  }
  const pv::BreathTrackerCounters& t = live_->tracker().counters();
  out.breaths_detected = t.breaths;
  if (const std::optional<pv::Breath> last = live_->tracker().last_breath()) {
    out.tidal_ml_last = last->tidal_ml;
    out.rate_bpm_last = last->rate_bpm();
    out.ie_ratio_last = last->inhale_s > 0 ? last->exhale_s / last->inhale_s : 0.0;
  }
  out.prediction_error_ml = live_->prediction_error_ml();
  const RefitCounts refits = live_->refit_counts();
  out.fits = refits.fitted;
  out.fits_failed = refits.failed;
  if (const std::optional<PatientShape>& shape = live_->fitted_shape()) {
    out.fit_weights = shape->weights;
    out.fit_steps = shape->steps;
    out.fit_rms_ml = shape->rms_ml;
  }
  return out;
}

}  // namespace lungstream::server
