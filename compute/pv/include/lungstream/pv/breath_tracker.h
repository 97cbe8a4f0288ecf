// BreathTracker: follows a measured breathing signal breath by breath, one
// sample at a time, as a bedside monitor does. docs/pv-model.md, "Following a
// measured breathing signal", describes the method and its tests.
//
// Contract: add() takes samples in time order; it never throws for bad input.
// A sample that cannot be used (non-finite, out of range, not later than the
// previous one, without the signal being followed) is refused, counted by its
// reason and leaves the state unchanged. Memory is fixed at construction
// (the last kRecentBreaths breaths); each sample costs O(1).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "lungstream/pv/breath_trace.h"
#include "lungstream/pv/breath_turning_points.h"
#include "lungstream/pv/pv.h"

namespace lungstream::pv {

struct BreathTrackerOptions {
  // A phase change is confirmed once the volume has moved this far from the
  // turning point (the larger of the two: an absolute floor, and a fraction of
  // the recent tidal volume), and the new phase has lasted min_phase_s, so
  // noise and small flow wobbles make no breath. The excursion counts from a
  // foot that follows the volume away from the turning point at up to
  // slow_drift_ml_s, so a slower drift (a leak not yet measured) is no breath.
  double min_excursion_ml = 40.0;
  double min_excursion_fraction = 0.15;
  double min_phase_s = 0.2;
  double slow_drift_ml_s = 50.0;
  // A phase begins where the volume leaves its extremum's level: from the
  // last times it was within turning_band_ml and 4 turning_band_ml of it,
  // extrapolated back as a parabola (a flow crossing zero at a steady slope),
  // never before the extremum. A pause at the extremum belongs to the phase
  // before; the level follows a pause that drifts (noise, a leak not quite
  // removed) by up to pause_drift_ml_s.
  double turning_band_ml = 3.0;
  double pause_drift_ml_s = 10.0;
  // A breath whose own leak, (inspired - expired) / duration, is further than
  // this fraction of its inspired volume (over the breath) from the median of
  // the last three breaths' did not return to its end-expiration (a double
  // trigger, stacking): it is measured with the median leak instead.
  double leak_outlier_fraction = 0.2;
  // A longer silence between two samples is a dropout: the breath in progress
  // is dropped and following restarts at the next confirmed phase.
  double max_gap_s = 0.5;
  // How many of the last breaths the online estimates average.
  int estimate_breaths = 4;
  // The patient's FRC, when the caller knows it (a flow or a relative volume
  // signal cannot measure it); carried into the estimates and the lung volume.
  std::optional<double> frc_ml;
  // Samples beyond these are refused.
  double max_abs_volume_ml = 20'000.0;
  double max_abs_flow_ml_s = 20'000.0;
};

// One whole breath, from the start of its inhalation to the start of the next.
// Times are on the samples' clock.
struct Breath {
  std::uint64_t index = 0;  // 0 for the first whole breath followed
  double start_s = 0.0;     // start of inhalation (end of the previous expiration)
  // Start of inhalation to start of exhalation, and on to the next inhalation;
  // an end-inspiratory pause counts in the first, an end-expiratory one in the second.
  double inhale_s = 0.0;
  double exhale_s = 0.0;
  double tidal_ml = 0.0;   // inspired volume, leak removed
  double leak_ml_s = 0.0;  // the flow that did not return, removed from this breath
  double duration_s() const { return inhale_s + exhale_s; }
  double rate_bpm() const { return 60.0 / duration_s(); }
};

// The lung now, after the latest accepted sample. A phase is known once it is
// confirmed (see BreathTrackerOptions: min_phase_s and the excursion after the
// turn), so `phase` changes that long after the breath's own turning point:
// a few tenths of a second.
struct BreathState {
  double time_s = 0.0;  // the latest accepted sample's
  // True from the first confirmed end-expiration inside the signal on; false
  // before it and from a dropout until the next one. While false, volume_ml is 0.
  bool following = false;
  Phase phase = Phase::exhale;           // meaningful when following
  double volume_ml = 0.0;                // above the last end-expiration, leak removed
  std::optional<double> lung_volume_ml;  // frc_ml + volume_ml, when the FRC is given
};

// Online estimates from the last estimate_breaths breaths, for publishing.
// Empty until the first whole breath.
struct BreathEstimates {
  int breaths = 0;  // how many breaths they average (0: none yet)
  double tidal_ml = 0.0;
  double breaths_per_min = 0.0;  // from the breaths' durations
  double inhale_s = 0.0;
  double exhale_s = 0.0;
  double ie_ratio = 0.0;         // E over I (2 means 1:2), as lungstream-pv fit reports it
  double leak_ml_s = 0.0;        // the leak removed from the flow now
  std::optional<double> frc_ml;  // the caller's, when given
};

// Why add() refused a sample; `accepted` when it did not.
enum class SampleVerdict { accepted, not_finite, out_of_range, not_after_previous, missing_signal };

struct BreathTrackerCounters {
  std::uint64_t accepted = 0;
  std::uint64_t not_finite = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t not_after_previous = 0;  // a time that goes backwards or repeats
  std::uint64_t missing_signal = 0;      // neither of flow and volume, or not the one followed
  std::uint64_t dropouts = 0;            // gaps longer than max_gap_s
  std::uint64_t breaths = 0;             // whole breaths completed
};

class BreathTracker {
 public:
  static constexpr std::size_t kRecentBreaths = 16;

  // Precondition: the options are positive where they are lengths, times and
  // counts (estimate_breaths in 1..kRecentBreaths); validate() says which is not.
  explicit BreathTracker(const BreathTrackerOptions& options = {});
  static Status validate(const BreathTrackerOptions& options);

  // The signal is the first sample's flow if it has one, else its volume; from
  // then on only samples carrying that signal are accepted.
  SampleVerdict add(const BreathSample& sample);

  const BreathState& state() const { return state_; }
  BreathEstimates estimates() const;
  const BreathTrackerCounters& counters() const { return counters_; }
  // The breath the latest sample completed, or the last one completed before;
  // empty until the first. counters().breaths tells when a new one arrived.
  std::optional<Breath> last_breath() const;

 private:
  enum class Signal { flow, volume };
  SampleVerdict check(const BreathSample& sample) const;
  std::uint64_t& refusals(SampleVerdict verdict);  // the counter of a refusal's reason
  void start_segment(const BreathSample& sample);
  void on_turning_point(const TurningPoint& point);
  void complete_breath(const TurningPoint& next_inhale);
  double median_leak(double newest_leak_ml_s) const;

  BreathTrackerOptions options_;
  double min_excursion_ml_;  // from the options and the recent tidal volume
  TurningPointDetector turning_points_;
  std::optional<Signal> signal_;
  BreathState state_;
  BreathTrackerCounters counters_;
  double last_flow_ml_s_ = 0.0;
  // The signal as volume: measured (a flow integrated) and with the leak removed.
  double raw_volume_ml_ = 0.0;
  double corrected_volume_ml_ = 0.0;
  double leak_ml_s_ = 0.0;  // removed from the flow now
  // The breath in progress: its start, and its exhalation once it began.
  std::optional<TurningPoint> inhale_start_, exhale_start_;
  std::array<Breath, kRecentBreaths> recent_{};  // a ring of the last breaths
  std::array<double, 2> previous_leaks_ml_s_{};  // the two breaths' before the newest, own
  int leaks_seen_ = 0;
};

}  // namespace lungstream::pv
