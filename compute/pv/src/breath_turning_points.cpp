// TurningPointDetector: hysteresis on the volume's excursion from its last
// extremum, with a minimum phase duration.
#include "lungstream/pv/breath_turning_points.h"

#include <algorithm>

namespace lungstream::pv {

void TurningPointDetector::reset() {
  started_ = false;
  phase_.reset();
}

TurningPointDetector::Extremum TurningPointDetector::start_at(double time_s, double volume_ml,
                                                              double payload,
                                                              bool at_segment_start) {
  return {volume_ml, time_s, time_s, payload, volume_ml, time_s, at_segment_start};
}

void TurningPointDetector::follow(Extremum& extremum, double sign, double time_s, double volume_ml,
                                  double payload) const {
  // sign * volume is lowest at the extremum being followed.
  if (sign * volume_ml < sign * extremum.volume_ml) {
    extremum = start_at(time_s, volume_ml, payload, false);
    return;
  }
  // The foot follows the volume back at once and away at most drift_ml_s.
  const double drifted =
      sign * extremum.band_base_ml + options_.drift_ml_s * (time_s - extremum.band_base_s);
  extremum.band_base_ml = sign * std::min(sign * volume_ml, drifted);
  extremum.band_base_s = time_s;
  if (sign * (volume_ml - extremum.band_base_ml) <= options_.band_ml) {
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
  // Measured from the drifting foot, so a slow drift (an unremoved leak) is no phase.
  if (sign * (volume_ml - extremum.band_base_ml) < min_excursion_ml) return std::nullopt;
  if (time_s - extremum.near_s < options_.min_phase_s) return std::nullopt;
  phase_ = begins;
  return TurningPoint{
      begins,           extremum.near_s,          extremum.volume_ml, extremum.reached_s,
      extremum.payload, extremum.at_segment_start};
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
