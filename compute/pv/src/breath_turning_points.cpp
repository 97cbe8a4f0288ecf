// TurningPointDetector: hysteresis on the volume's excursion from its last
// extremum, with a minimum phase duration.
#include "lungstream/pv/breath_turning_points.h"

#include <algorithm>

namespace lungstream::pv {

void TurningPointDetector::reset() {
  started_ = false;
  phase_.reset();
}

void TurningPointDetector::Foot::follow(double sign, double time_now_s, double volume_now_ml,
                                        double rate_ml_s) {
  // sign * volume is lowest at the extremum.
  const double drifted = sign * volume_ml + rate_ml_s * (time_now_s - time_s);
  volume_ml = sign * std::min(sign * volume_now_ml, drifted);
  time_s = time_now_s;
}

TurningPointDetector::Extremum TurningPointDetector::start_at(double time_s, double volume_ml,
                                                              double payload,
                                                              bool at_segment_start) {
  const Foot foot{volume_ml, time_s};
  return {volume_ml, time_s, payload, time_s, time_s, foot, foot, at_segment_start};
}

void TurningPointDetector::follow(Extremum& extremum, double sign, double time_s, double volume_ml,
                                  double payload) const {
  if (sign * volume_ml < sign * extremum.volume_ml) {
    extremum = start_at(time_s, volume_ml, payload, false);
    return;
  }
  extremum.slow.follow(sign, time_s, volume_ml, options_.slow_drift_ml_s);
  extremum.pause.follow(sign, time_s, volume_ml, options_.pause_drift_ml_s);
  const double above_level = sign * (volume_ml - extremum.pause.volume_ml);
  if (above_level <= 4.0 * options_.band_ml) extremum.near_wide_s = time_s;
  if (above_level <= options_.band_ml) {
    extremum.near_s = time_s;
    // Held that long, the first sample was a pause, not the middle of a phase.
    if (extremum.near_s - extremum.reached_s >= options_.min_phase_s)
      extremum.at_segment_start = false;
  }
}

std::optional<TurningPoint> TurningPointDetector::confirm(const Extremum& extremum, Phase begins,
                                                          double sign, double time_s,
                                                          double volume_ml,
                                                          double min_excursion_ml) {
  if (sign * (volume_ml - extremum.slow.volume_ml) < min_excursion_ml) return std::nullopt;
  if (time_s - extremum.near_s < options_.min_phase_s) return std::nullopt;
  phase_ = begins;
  // V - level = a (t - t0)^2 leaves band_ml at t0 + d and 4 band_ml at t0 + 2d.
  const double began_s =
      std::clamp(2.0 * extremum.near_s - extremum.near_wide_s, extremum.reached_s, extremum.near_s);
  return TurningPoint{begins,
                      began_s,
                      extremum.volume_ml,
                      extremum.reached_s,
                      extremum.payload,
                      extremum.at_segment_start};
}

std::optional<TurningPoint> TurningPointDetector::add(double time_s, double volume_ml,
                                                      double payload, double min_excursion_ml) {
  if (!started_) {
    started_ = true;
    trough_ = peak_ = start_at(time_s, volume_ml, payload, true);
    return std::nullopt;
  }
  const bool seek_trough = phase_ != Phase::inhale;  // exhaling, or the phase is unknown
  const bool seek_peak = phase_ != Phase::exhale;
  if (seek_trough) follow(trough_, +1.0, time_s, volume_ml, payload);
  if (seek_peak) follow(peak_, -1.0, time_s, volume_ml, payload);
  std::optional<TurningPoint> found;
  if (seek_trough)
    found = confirm(trough_, Phase::inhale, +1.0, time_s, volume_ml, min_excursion_ml);
  if (!found && seek_peak)
    found = confirm(peak_, Phase::exhale, -1.0, time_s, volume_ml, min_excursion_ml);
  // The new phase follows the opposite extremum from this sample on.
  if (found && found->begins == Phase::inhale) peak_ = start_at(time_s, volume_ml, payload, false);
  if (found && found->begins == Phase::exhale)
    trough_ = start_at(time_s, volume_ml, payload, false);
  return found;
}

}  // namespace lungstream::pv
