// Turning points of a volume signal with hysteresis: the troughs where
// inhalation starts and the peaks where exhalation starts. BreathTracker runs
// it on the leak-corrected volume (a flow signal integrated).
#pragma once

#include <optional>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {

struct TurningPoint {
  Phase begins = Phase::inhale;  // inhale at a trough, exhale at a peak
  double time_s = 0.0;           // when the phase began (see Options::band_ml)
  double volume_ml = 0.0;        // the extremum, on the detector's volume
  double reached_s = 0.0;        // when the extremum itself was reached
  double payload = 0.0;          // the caller's value at reached_s (the raw volume)
  bool at_segment_start =
      false;  // the extremum is the segment's first sample: maybe not a real one
};

class TurningPointDetector {
 public:
  struct Options {
    // A turn is confirmed once the volume has moved min_excursion_ml (given
    // per sample) from the extremum and min_phase_s has passed since it left
    // the band. The excursion counts from a foot that follows the volume away
    // from the extremum at up to slow_drift_ml_s, so a slower drift (a leak
    // not yet measured) makes no phase.
    double min_phase_s;
    double slow_drift_ml_s;
    // A phase begins where the volume leaves the extremum's level: the times
    // it last was within band_ml and within 4 band_ml of it, extrapolated back
    // as a parabola (a flow that crosses zero at a steady slope), and never
    // before the extremum itself. A pause at the extremum so belongs to the
    // phase before. The level follows a pause that drifts (noise, a leak not
    // quite removed) by up to pause_drift_ml_s.
    double band_ml;
    double pause_drift_ml_s;
  };
  explicit TurningPointDetector(const Options& options) : options_(options) {}

  // Forgets the signal (after a dropout): the next sample starts a segment whose
  // phase is unknown until its first turning point.
  void reset();

  // One sample; returns the turning point it confirms.
  std::optional<TurningPoint> add(double time_s, double volume_ml, double payload,
                                  double min_excursion_ml);

  std::optional<Phase> phase() const { return phase_; }

 private:
  // A level that follows the volume back towards the extremum at once and
  // away from it at most at a given rate.
  struct Foot {
    double volume_ml = 0.0, time_s = 0.0;
    void follow(double sign, double time_now_s, double volume_now_ml, double rate_ml_s);
  };
  struct Extremum {
    double volume_ml = 0.0, reached_s = 0.0, payload = 0.0;
    double near_s = 0.0, near_wide_s = 0.0;  // last within band_ml, 4 band_ml of the level
    Foot slow, pause;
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
