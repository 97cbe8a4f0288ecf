// Turning points of a volume signal with hysteresis: the troughs where
// inhalation starts and the peaks where exhalation starts. Used by
// BreathTracker on the leak-corrected volume (a flow signal integrated).
#pragma once

#include <optional>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {

struct TurningPoint {
  Phase begins = Phase::inhale;  // inhale at a trough, exhale at a peak
  double time_s = 0.0;     // when the phase began: the volume left the band about the extremum
  double volume_ml = 0.0;  // the extremum, on the detector's volume
  double reached_s = 0.0;  // when the extremum itself was reached
  double payload = 0.0;    // the caller's value at reached_s (the raw volume)
  bool at_segment_start =
      false;  // the extremum is the segment's first sample: maybe not a real one
};

class TurningPointDetector {
 public:
  // A phase begins where the volume leaves a band of band_ml about the
  // extremum, so a pause there belongs to the phase before. The band's foot
  // follows a pause that drifts (noise, a leak not quite removed) by up to
  // drift_ml_s.
  struct Options {
    double min_phase_s, band_ml, drift_ml_s;
  };
  explicit TurningPointDetector(const Options& options) : options_(options) {}

  // Forgets the signal (after a dropout): the next sample starts a segment whose
  // phase is unknown until its first turning point.
  void reset();

  // One sample; returns the turning point it confirms: the volume has moved at
  // least min_excursion_ml from the band's drifting foot and min_phase_s has
  // passed since it left the band.
  std::optional<TurningPoint> add(double time_s, double volume_ml, double payload,
                                  double min_excursion_ml);

  std::optional<Phase> phase() const { return phase_; }

 private:
  struct Extremum {
    double volume_ml = 0.0, reached_s = 0.0, near_s = 0.0, payload = 0.0;
    double band_base_ml = 0.0, band_base_s = 0.0;  // the band's foot, drifting after the pause
    bool at_segment_start = true;
  };
  static Extremum start_at(double time_s, double volume_ml, double payload, bool at_segment_start);
  // Follows the trough (sign +1) or the peak (sign -1).
  void follow(Extremum& extremum, double sign, double time_s, double volume_ml,
              double payload) const;
  std::optional<TurningPoint> confirm(const Extremum& extremum, Phase begins, double sign,
                                      double time_s, double volume_ml, double min_excursion_ml);

  Options options_;
  bool started_ = false;
  std::optional<Phase> phase_;
  Extremum trough_, peak_;
};

}  // namespace lungstream::pv
