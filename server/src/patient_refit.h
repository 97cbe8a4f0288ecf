// The PV shape of the patient in front of the sensor (the damping weights,
// their levels and N), refitted from the breaths the tracker follows: the
// followed volume (FRC plus the volume above end-expiration) is kept at
// 25 Hz, and after every kBreathsPerFit completed breaths pv::fit_volume_trace
// (docs/pv-model.md, "Fitting") runs over those breaths on a thread of its
// own, so the frame loop never waits for it (a fit takes a few hundred ms).
// The model that carries the lung through a dropout, and StreamInfo, use the
// newest fit.
//
// Contract: add, breath_completed and take are the frame loop's (not
// thread-safe among themselves); the worker only touches the job it was
// handed and the result under the mutex. A fit that fails, or whose patient
// pv::validate refuses, is counted and logged once a minute; the previous
// shape stays. Memory is bounded: at most kMaxSamples samples are kept.
// The destructor waits for a fit in progress.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "lungstream/pv/pv.h"

namespace lungstream::server {

struct RefitCounts {
  std::uint64_t started = 0, fitted = 0, failed = 0;
};

// What the newest fit found, for StreamInfo, the stats and the metrics.
struct PatientShape {
  std::vector<double> weights, levels;
  int steps = 0;
  double rms_ml = 0.0;     // residual of the fit over its breaths
  double from_s = 0.0, to_s = 0.0;  // the breaths it covered, tracker time
};

class PatientRefit {
 public:
  static constexpr int kBreathsPerFit = 4;
  static constexpr double kSampleHz = 25.0;
  // Ten breaths of 6 s at 25 Hz.
  static constexpr std::size_t kMaxSamples = 1500;

  explicit PatientRefit(pv::Patient configured);
  ~PatientRefit();
  PatientRefit(const PatientRefit&) = delete;
  PatientRefit& operator=(const PatientRefit&) = delete;

  // A followed sample: tracker time (s) and the lung volume (ml).
  void add(double time_s, double volume_ml);
  // A breath completed, from start_s to end_s (the next inhalation's start).
  void breath_completed(double start_s, double end_s);
  // The newest fit, once, when one landed since the last call.
  std::optional<PatientShape> take();
  RefitCounts counts() const;

 private:
  struct Job {
    std::vector<double> time_s, volume_ml;
    double from_s = 0.0, to_s = 0.0;
  };
  void work();
  void finish(const Job& job);

  pv::Patient configured_;
  std::deque<std::pair<double, double>> samples_;  // (time_s, volume_ml)
  std::deque<double> breath_starts_;               // of the completed breaths, oldest first
  double last_kept_s_ = -1e300;
  int breaths_since_fit_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<Job> job_;  // handed to the worker; empty while it fits
  bool busy_ = false, stop_ = false;
  std::optional<PatientShape> result_;
  RefitCounts counts_;
  std::chrono::steady_clock::time_point last_failure_log_{};
  std::thread worker_;  // last: it starts once the rest exists
};

}  // namespace lungstream::server
