#include "live_breathing.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lungstream::server {
namespace {

// A hand-back's difference fades out over at least this long, and no faster
// than kMaxFadeMlS, so it adds at most a couple of ml to a frame's change.
constexpr double kBlendS = 1.0;
constexpr double kMaxFadeMlS = 200.0;
// Time constant of the flow the prediction extrapolates with.
constexpr double kFlowSmoothingS = 0.05;
// Predictions awaiting their instant (more than a second of 1 kHz frames).
constexpr std::size_t kMaxPendingPredictions = 1024;

pv::BreathTrackerOptions tracker_options(const LiveBreathingOptions& o) {
  pv::BreathTrackerOptions t;
  t.max_gap_s = o.dropout_s;
  t.frc_ml = o.patient.pv.frc_ml;
  return t;
}

ModelContinuation first_model(const pv::Patient& patient) {
  pv::BreathingSample rest;
  rest.volume_ml = patient.pv.frc_ml;
  rest.phase = pv::Phase::inhale;
  auto model = ModelContinuation::start(patient, {}, rest, 0.0);
  // The configuration was validated with this very timeline.
  if (!model) throw std::runtime_error("breathing model: " + model.error().message);
  return std::move(model).value();
}

}  // namespace

LiveBreathing::LiveBreathing(const LiveBreathingOptions& options, std::int64_t origin_ns)
    : options_(options),
      origin_ns_(origin_ns),
      tracker_(tracker_options(options)),
      model_(first_model(options.patient)),
      refit_(std::make_unique<PatientRefit>(options.patient)) {}

void LiveBreathing::add(const TimedSample& timed) {
  pv::BreathSample sample = timed.sample;
  sample.time_s = seconds(timed.time_ns);  // one clock for every source: the server's
  if (tracker_.add(sample) != pv::SampleVerdict::accepted) {
    ++counts_.tracker_rejected;
    return;
  }
  ++counts_.samples;
  const pv::BreathState& state = tracker_.state();
  if (previous_sample_ns_) {
    const double dt = sample.time_s - seconds(*previous_sample_ns_);
    const double flow = (state.volume_ml - previous_volume_ml_) / dt;
    const double weight = std::min(1.0, dt / kFlowSmoothingS);
    // A baseline reset at end-expiration is no flow.
    if (std::abs(flow) <= 2e4) flow_ml_s_ += weight * (flow - flow_ml_s_);
  }
  if (state.following && state.phase != phase_) {
    phase_ = state.phase;
    phase_start_s_ = sample.time_s;
  }
  check_predictions(timed.time_ns, options_.patient.pv.frc_ml + state.volume_ml);
  feed_refit(sample.time_s);
  previous_volume_ml_ = state.volume_ml;
  previous_sample_ns_ = timed.time_ns;
  newest_ = timed;
  newest_depicted_ = false;
}

void LiveBreathing::check_predictions(std::int64_t sample_ns, double volume_ml) {
  while (!predictions_.empty() && predictions_.front().target_ns <= sample_ns) {
    const Prediction& p = predictions_.front();
    // The measured volume at the prediction's instant, between the two samples around it.
    double measured = volume_ml;
    if (previous_sample_ns_ && *previous_sample_ns_ < sample_ns && p.target_ns >= *previous_sample_ns_) {
      const double w = static_cast<double>(p.target_ns - *previous_sample_ns_) /
                       static_cast<double>(sample_ns - *previous_sample_ns_);
      measured = options_.patient.pv.frc_ml + previous_volume_ml_ +
                 w * (volume_ml - options_.patient.pv.frc_ml - previous_volume_ml_);
    }
    prediction_error_ml_.add(std::abs(p.volume_ml - measured));
    predictions_.pop_front();
  }
}

void LiveBreathing::feed_refit(double time_s) {
  const pv::BreathState& state = tracker_.state();
  if (state.following) refit_->add(time_s, options_.patient.pv.frc_ml + state.volume_ml);
  if (tracker_.counters().breaths == breaths_refitted_) return;
  breaths_refitted_ = tracker_.counters().breaths;
  if (const std::optional<pv::Breath> b = tracker_.last_breath())
    refit_->breath_completed(b->start_s, b->start_s + b->duration_s());
}

bool LiveBreathing::signal_fresh(std::int64_t now_ns) const {
  return newest_ && tracker_.state().following &&
         static_cast<double>(now_ns - newest_->time_ns) <= options_.dropout_s * 1e9;
}

pv::BreathingSample LiveBreathing::measured(double extrapolate_s) const {
  const pv::BreathState& state = tracker_.state();
  pv::BreathingSample s;
  s.time_s = state.time_s + extrapolate_s;
  s.phase = state.phase;
  s.flow_ml_s = flow_ml_s_;
  s.volume_ml = options_.patient.pv.frc_ml + state.volume_ml + flow_ml_s_ * extrapolate_s;
  const pv::BreathEstimates e = tracker_.estimates();
  const double phase_s = e.breaths == 0 ? 0.0 : state.phase == pv::Phase::inhale ? e.inhale_s
                                                                                 : e.exhale_s;
  s.phase_fraction =
      phase_s > 0 ? std::clamp((s.time_s - phase_start_s_) / phase_s, 0.0, 1.0) : 0.0;
  if (newest_ && newest_->sample.pressure_cmh2o) {
    s.pressure_cmh2o = *newest_->sample.pressure_cmh2o;
  } else {
    // The PV loop's branch of the measured phase: the single-compartment
    // pressure with the flow's sign held to the phase, so noise near a
    // turning point cannot cross to the other branch.
    const double flow = state.phase == pv::Phase::inhale ? std::max(0.0, flow_ml_s_)
                                                         : std::min(0.0, flow_ml_s_);
    s.pressure_cmh2o = pv::pressure_cmh2o(options_.patient.mechanics, options_.patient.pv.frc_ml,
                                          s.volume_ml, flow);
  }
  return s;
}

void LiveBreathing::hand_over_to_model(std::int64_t now_ns) {
  ++counts_.dropouts;
  auto model = ModelContinuation::start(options_.patient, tracker_.estimates(), last_.sample,
                                        seconds(now_ns));
  if (!model)  // estimates the PV model cannot breathe: the configured patient instead
    model = ModelContinuation::start(options_.patient, {}, last_.sample, seconds(now_ns));
  if (model) model_ = std::move(model).value();
  if (counts_.dropouts == 1)
    spdlog::warn(
        "breathing: no sample for {} s: the model carries on from the last estimated breathing "
        "(said once; dropouts are counted)",
        options_.dropout_s);
  live_ = false;
}

void LiveBreathing::hand_back_to_signal(std::int64_t now_ns, const pv::BreathingSample& live) {
  if (counts_.resumed++ == 0)
    spdlog::info("breathing: following the signal (the model's difference fades out at {} ml/s)",
                 kMaxFadeMlS);
  blend_offset_ml_ = model_.sample(seconds(now_ns)).volume_ml - live.volume_ml;
  blend_start_s_ = seconds(now_ns);
  blend_duration_s_ = std::max(kBlendS, std::abs(blend_offset_ml_) / kMaxFadeMlS);
  live_ = true;
}

void LiveBreathing::clamp(pv::BreathingSample& s) {
  const double v = std::clamp(s.volume_ml, options_.min_volume_ml, options_.max_volume_ml);
  if (v != s.volume_ml) ++counts_.clamped;
  s.volume_ml = v;
}

DepictedBreath LiveBreathing::depict(std::int64_t now_ns) {
  if (std::optional<PatientShape> shape = refit_->take()) {
    options_.patient.pv.weights = shape->weights;
    options_.patient.pv.levels = shape->levels;
    options_.patient.pv.steps = shape->steps;
    fitted_shape_ = std::move(shape);
  }
  DepictedBreath out;
  const double now_s = seconds(now_ns);
  if (signal_fresh(now_ns)) {
    const double predict_s = options_.predict_ms / 1000.0;
    pv::BreathingSample live = measured(predict_s);
    if (!live_) hand_back_to_signal(now_ns, live);
    live.volume_ml +=
        blend_offset_ml_ * std::max(0.0, 1.0 - (now_s - blend_start_s_) / blend_duration_s_);
    out.sample = live;
    out.live = true;
    out.depicts_time_ns = newest_->time_ns + static_cast<std::int64_t>(std::llround(predict_s * 1e9));
    if (!newest_depicted_) {
      out.new_sample_arrived = newest_->arrived;
      newest_depicted_ = true;
      if (predict_s > 0 && predictions_.size() < kMaxPendingPredictions)
        predictions_.push_back({out.depicts_time_ns, live.volume_ml});
    }
  } else {
    if (live_) hand_over_to_model(now_ns);
    out.sample = model_.sample(now_s);
    out.depicts_time_ns = now_ns;
  }
  clamp(out.sample);
  out.depicts_time_ns = std::max(out.depicts_time_ns, last_.depicts_time_ns);
  last_ = out;
  return out;
}

}  // namespace lungstream::server
