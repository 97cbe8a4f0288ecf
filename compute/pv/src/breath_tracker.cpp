// BreathTracker: the signal as a leak-corrected volume, its turning points,
// and the breaths between them.
#include "lungstream/pv/breath_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lungstream::pv {
namespace {

bool finite_or_absent(const std::optional<double>& value) {
  return !value || std::isfinite(*value);
}

bool within(const std::optional<double>& value, double max_abs) {
  return !value || std::abs(*value) <= max_abs;
}

}  // namespace

Status BreathTracker::validate(const BreathTrackerOptions& options) {
  auto positive = [](double value) { return std::isfinite(value) && value > 0.0; };
  if (!positive(options.min_excursion_ml)) return invalid_argument("min_excursion_ml must be > 0");
  if (!(options.min_excursion_fraction >= 0.0 && options.min_excursion_fraction < 1.0))
    return invalid_argument("min_excursion_fraction must be in [0, 1)");
  if (!positive(options.min_phase_s)) return invalid_argument("min_phase_s must be > 0");
  if (!(options.turning_band_ml >= 0.0 && options.turning_band_ml < options.min_excursion_ml))
    return invalid_argument("turning_band_ml must be in [0, min_excursion_ml)");
  if (!positive(options.pause_drift_ml_s)) return invalid_argument("pause_drift_ml_s must be > 0");
  if (!positive(options.slow_drift_ml_s)) return invalid_argument("slow_drift_ml_s must be > 0");
  if (!(options.leak_outlier_fraction > 0.0))
    return invalid_argument("leak_outlier_fraction must be > 0");
  if (!positive(options.max_gap_s)) return invalid_argument("max_gap_s must be > 0");
  if (options.estimate_breaths < 1 || options.estimate_breaths > static_cast<int>(kRecentBreaths))
    return invalid_argument("estimate_breaths must be in [1, " + std::to_string(kRecentBreaths) +
                            "]");
  if (options.frc_ml && !positive(*options.frc_ml)) return invalid_argument("frc_ml must be > 0");
  if (!positive(options.max_abs_volume_ml) || !positive(options.max_abs_flow_ml_s))
    return invalid_argument("the sample ranges must be > 0");
  return Ok{};
}

BreathTracker::BreathTracker(const BreathTrackerOptions& options)
    : options_(options),
      min_excursion_ml_(options.min_excursion_ml),
      turning_points_({options.min_phase_s, options.slow_drift_ml_s, options.turning_band_ml,
                       options.pause_drift_ml_s}) {}

SampleVerdict BreathTracker::check(const BreathSample& sample) const {
  if (!std::isfinite(sample.time_s) || !finite_or_absent(sample.volume_ml) ||
      !finite_or_absent(sample.flow_ml_s) || !finite_or_absent(sample.pressure_cmh2o))
    return SampleVerdict::not_finite;
  const bool has_signal = signal_ == Signal::flow     ? sample.flow_ml_s.has_value()
                          : signal_ == Signal::volume ? sample.volume_ml.has_value()
                                                      : sample.flow_ml_s || sample.volume_ml;
  if (!has_signal) return SampleVerdict::missing_signal;
  if (!within(sample.volume_ml, options_.max_abs_volume_ml) ||
      !within(sample.flow_ml_s, options_.max_abs_flow_ml_s))
    return SampleVerdict::out_of_range;
  if (counters_.accepted > 0 && sample.time_s <= state_.time_s)
    return SampleVerdict::not_after_previous;
  return SampleVerdict::accepted;
}

std::uint64_t& BreathTracker::refusals(SampleVerdict verdict) {
  switch (verdict) {
    case SampleVerdict::not_finite:
      return counters_.not_finite;
    case SampleVerdict::out_of_range:
      return counters_.out_of_range;
    case SampleVerdict::not_after_previous:
      return counters_.not_after_previous;
    case SampleVerdict::missing_signal:
      return counters_.missing_signal;
    case SampleVerdict::accepted:
      break;
  }
  throw std::logic_error("an accepted sample has no refusal counter");
}

SampleVerdict BreathTracker::add(const BreathSample& sample) {
  const SampleVerdict verdict = check(sample);
  if (verdict != SampleVerdict::accepted) {
    ++refusals(verdict);
    return verdict;
  }
  const bool first = counters_.accepted++ == 0;
  if (first) signal_ = sample.flow_ml_s ? Signal::flow : Signal::volume;
  const double dt = first ? 0.0 : sample.time_s - state_.time_s;
  if (!first && dt > options_.max_gap_s) ++counters_.dropouts;
  if (first || dt > options_.max_gap_s) {
    start_segment(sample);
    return verdict;
  }
  const double before = raw_volume_ml_;
  if (signal_ == Signal::flow) {
    raw_volume_ml_ += 0.5 * (last_flow_ml_s_ + *sample.flow_ml_s) * dt;  // trapezoid
    last_flow_ml_s_ = *sample.flow_ml_s;
  } else {
    raw_volume_ml_ = *sample.volume_ml;
  }
  corrected_volume_ml_ += raw_volume_ml_ - before - leak_ml_s_ * dt;
  state_.time_s = sample.time_s;
  if (auto point = turning_points_.add(sample.time_s, corrected_volume_ml_, raw_volume_ml_,
                                       min_excursion_ml_))
    on_turning_point(*point);
  if (auto phase = turning_points_.phase()) state_.phase = *phase;
  state_.following = state_.following && inhale_start_.has_value();
  state_.volume_ml = state_.following ? corrected_volume_ml_ - inhale_start_->volume_ml : 0.0;
  if (options_.frc_ml && state_.following)
    state_.lung_volume_ml = *options_.frc_ml + state_.volume_ml;
  return verdict;
}

// The first sample, or the first after a dropout: the volume is known again
// only from the next end-expiration on.
void BreathTracker::start_segment(const BreathSample& sample) {
  turning_points_.reset();
  inhale_start_.reset();
  exhale_start_.reset();
  last_flow_ml_s_ = sample.flow_ml_s.value_or(0.0);
  raw_volume_ml_ = signal_ == Signal::volume ? *sample.volume_ml : 0.0;
  corrected_volume_ml_ = raw_volume_ml_;
  state_ = BreathState{};
  state_.time_s = sample.time_s;
  (void)turning_points_.add(sample.time_s, corrected_volume_ml_, raw_volume_ml_, min_excursion_ml_);
}

void BreathTracker::on_turning_point(const TurningPoint& point) {
  if (point.begins == Phase::exhale) {
    if (inhale_start_) exhale_start_ = point;
    return;
  }
  if (inhale_start_ && exhale_start_) complete_breath(point);
  exhale_start_.reset();
  // A trough at the segment's first sample may be the middle of an inhalation.
  if (point.at_segment_start) {
    inhale_start_.reset();
    return;
  }
  inhale_start_ = point;
  state_.following = true;
}

void BreathTracker::complete_breath(const TurningPoint& next_inhale) {
  const TurningPoint& start = *inhale_start_;
  const TurningPoint& peak = *exhale_start_;
  // Over a whole breath the lung returns to its end-expiratory volume, so what
  // the measured volume gained is leak, spread evenly over the breath.
  const double inspired = peak.payload - start.payload;
  const double expired = peak.payload - next_inhale.payload;
  const double span_s = next_inhale.reached_s - start.reached_s;
  const double own_leak = (inspired - expired) / span_s;
  const double median = median_leak(own_leak);
  const bool returned =
      std::abs(own_leak - median) * span_s <= options_.leak_outlier_fraction * std::abs(inspired);
  Breath breath;
  breath.index = counters_.breaths;
  breath.start_s = start.time_s;
  breath.inhale_s = peak.time_s - start.time_s;
  breath.exhale_s = next_inhale.time_s - peak.time_s;
  breath.leak_ml_s = returned ? own_leak : median;
  breath.tidal_ml = inspired - breath.leak_ml_s * (peak.reached_s - start.reached_s);
  recent_[counters_.breaths % kRecentBreaths] = breath;
  ++counters_.breaths;
  previous_leaks_ml_s_ = {previous_leaks_ml_s_[1], own_leak};
  ++leaks_seen_;
  leak_ml_s_ =
      std::clamp(breath.leak_ml_s, -options_.max_abs_flow_ml_s, options_.max_abs_flow_ml_s);
  min_excursion_ml_ =
      std::max(options_.min_excursion_ml, options_.min_excursion_fraction * estimates().tidal_ml);
}

// The median of the newest breath's own leak and the two before it, so one
// breath that did not return to end-expiration does not tilt the others.
double BreathTracker::median_leak(double newest_leak_ml_s) const {
  if (leaks_seen_ == 0) return newest_leak_ml_s;
  if (leaks_seen_ == 1) return 0.5 * (newest_leak_ml_s + previous_leaks_ml_s_[1]);
  std::array<double, 3> leaks{previous_leaks_ml_s_[0], previous_leaks_ml_s_[1], newest_leak_ml_s};
  std::sort(leaks.begin(), leaks.end());
  return leaks[1];
}

BreathEstimates BreathTracker::estimates() const {
  BreathEstimates e;
  e.frc_ml = options_.frc_ml;
  e.leak_ml_s = leak_ml_s_;
  const auto n = static_cast<int>(std::min<std::uint64_t>(
      counters_.breaths, static_cast<std::uint64_t>(options_.estimate_breaths)));
  if (n == 0) return e;
  double tidal = 0.0, inhale = 0.0, exhale = 0.0;
  for (int i = 0; i < n; ++i) {
    const Breath& b =
        recent_[(counters_.breaths - 1 - static_cast<std::uint64_t>(i)) % kRecentBreaths];
    tidal += b.tidal_ml;
    inhale += b.inhale_s;
    exhale += b.exhale_s;
  }
  e.breaths = n;
  e.tidal_ml = tidal / n;
  e.inhale_s = inhale / n;
  e.exhale_s = exhale / n;
  e.breaths_per_min = 60.0 * n / (inhale + exhale);
  e.ie_ratio = exhale / inhale;
  return e;
}

std::optional<Breath> BreathTracker::last_breath() const {
  if (counters_.breaths == 0) return std::nullopt;
  return recent_[(counters_.breaths - 1) % kRecentBreaths];
}

}  // namespace lungstream::pv
