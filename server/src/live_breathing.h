// The breathing a live source (a replayed trace or a sensor) makes the lung
// do, frame by frame. Accepted samples go through the BreathTracker (end-
// expiration, phase, the online estimates); each frame then depicts the
// newest sample's instant (plus --predict-ms, extrapolated with the recent
// flow), its volume FRC plus the measured volume above end-expiration, on the
// measured phase, its pressure the sensor's or else that of the PV loop's
// branch of the measured phase at that volume. Before the first followed sample, and when the source has
// been silent longer than --dropout-s, the model carries the lung
// (ModelContinuation: the last estimated breathing, without a jump); when
// samples come back, the difference between the model and the signal fades
// out over a second or more (at most 200 ml/s). Volumes are kept within what the mesh's model reaches.
//
// Past predictions are compared with the measured volume once their instant
// arrives (the absolute difference, in ml). The followed volume also feeds
// PatientRefit: its newest PV shape is the model's for the next dropout.
//
// Contract: not thread-safe: the frame loop owns it. Allocates at
// construction and when the model takes over (a PV timeline).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "breath_queue.h"
#include "latency_histogram.h"
#include "lungstream/pv/breath_tracker.h"
#include "lungstream/pv/pv.h"
#include "model_continuation.h"
#include "patient_refit.h"

namespace lungstream::server {

struct LiveBreathingOptions {
  pv::Patient patient;  // FRC and the PV constants; the model's breathing until estimates exist
  double dropout_s = 0.5;
  double predict_ms = 0.0;
  // What the mesh's model reaches (PV volumes, ml); depicted volumes are clamped to it.
  double min_volume_ml = 0.0, max_volume_ml = 1e9;
};

struct DepictedBreath {
  pv::BreathingSample sample;  // volume_ml: FRC + the volume above end-expiration
  std::int64_t depicts_time_ns = 0;  // server wall clock; never earlier than the last frame's
  bool live = false;                 // from the signal (false: the model)
  // When the newest sample arrived, if this frame is the first to depict it.
  std::optional<std::chrono::steady_clock::time_point> new_sample_arrived;
};

struct LiveBreathingCounts {
  std::uint64_t samples = 0;           // accepted samples given to the tracker
  std::uint64_t tracker_rejected = 0;  // refused by the tracker (e.g. a signal it does not follow)
  std::uint64_t dropouts = 0;          // hand-overs to the model after a silence
  std::uint64_t resumed = 0;           // hand-backs to the signal
  std::uint64_t clamped = 0;           // frames whose volume was beyond the mesh's model
};

class LiveBreathing {
 public:
  // origin_ns: the server wall-clock instant the tracker's seconds count from.
  LiveBreathing(const LiveBreathingOptions& options, std::int64_t origin_ns);

  void add(const TimedSample& sample);
  // The breathing the frame due at now_ns (server wall clock) depicts.
  DepictedBreath depict(std::int64_t now_ns);

  const LiveBreathingCounts& counts() const { return counts_; }
  bool following_signal() const { return live_; }
  const pv::BreathTracker& tracker() const { return tracker_; }
  const LatencyHistogram& prediction_error_ml() const { return prediction_error_ml_; }
  // The PV shape refitted from the followed breaths (empty before the first fit).
  const std::optional<PatientShape>& fitted_shape() const { return fitted_shape_; }
  RefitCounts refit_counts() const { return refit_->counts(); }
  // The configured patient with the newest fitted shape.
  const pv::Patient& patient() const { return options_.patient; }

 private:
  double seconds(std::int64_t ns) const { return static_cast<double>(ns - origin_ns_) / 1e9; }
  bool signal_fresh(std::int64_t now_ns) const;
  pv::BreathingSample measured(double extrapolate_s) const;
  void hand_over_to_model(std::int64_t now_ns);
  void hand_back_to_signal(std::int64_t now_ns, const pv::BreathingSample& live);
  void check_predictions(std::int64_t sample_ns, double volume_ml);
  void clamp(pv::BreathingSample& sample);
  void feed_refit(double time_s);

  LiveBreathingOptions options_;
  std::int64_t origin_ns_;
  pv::BreathTracker tracker_;
  ModelContinuation model_;
  bool live_ = false;
  // The newest accepted sample: its instant, its arrival, and whether a frame depicted it.
  std::optional<TimedSample> newest_;
  bool newest_depicted_ = false;
  // The flow from the tracker's volume, smoothed, for the prediction.
  double flow_ml_s_ = 0.0;
  double previous_volume_ml_ = 0.0;
  std::optional<std::int64_t> previous_sample_ns_;
  // When the measured phase last changed, for phase_fraction.
  pv::Phase phase_ = pv::Phase::exhale;
  double phase_start_s_ = 0.0;
  // A hand-back's difference (model - signal), faded out from blend_start_s_.
  double blend_offset_ml_ = 0.0, blend_start_s_ = 0.0, blend_duration_s_ = 1.0;
  DepictedBreath last_;
  struct Prediction {
    std::int64_t target_ns;
    double volume_ml;
  };
  std::deque<Prediction> predictions_;
  LatencyHistogram prediction_error_ml_;
  LiveBreathingCounts counts_;
  std::unique_ptr<PatientRefit> refit_;
  std::uint64_t breaths_refitted_ = 0;  // the tracker's breaths handed to refit_
  std::optional<PatientShape> fitted_shape_;
};

}  // namespace lungstream::server
