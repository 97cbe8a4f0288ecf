// What the breathing source did in a run: the `breathing` object of
// --stats-json and the lungstream_server_breath_* metrics.
//
// Keys: source (model, replay or dds), live (following the signal at the
// end), samples_received, samples_rejected, rejected {not_finite,
// out_of_range, empty, backwards, duplicate, over_message_limit, tracker},
// messages_rejected, queue_dropped, other_streams, breaths_detected,
// tidal_ml_last, rate_bpm_last, ie_ratio_last, dropouts, resumed,
// volume_clamped, sensor_clock_offset_s (server clock minus the sensor's),
// sample_to_publish_ms {p50, p99, max}, prediction_error_ml {p50, p99, max},
// pv_fit {fits, failed, weights, steps, rms_ml} (PatientRefit's newest).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "breath_sample_check.h"
#include "latency_histogram.h"

namespace lungstream::server {

struct BreathingStats {
  std::string source = "model";
  bool live = false;
  std::uint64_t samples_received = 0;  // every sample that arrived (file rows, DDS samples)
  SampleRejections rejected;           // by the server's check
  std::uint64_t over_message_limit = 0, tracker_rejected = 0;
  std::uint64_t messages_rejected = 0;  // BreathSamples that did not parse
  std::uint64_t queue_dropped = 0;      // the oldest samples dropped by a flood
  std::uint64_t other_streams = 0;
  std::uint64_t breaths_detected = 0, dropouts = 0, resumed = 0, volume_clamped = 0;
  double tidal_ml_last = 0.0, rate_bpm_last = 0.0, ie_ratio_last = 0.0;
  double sensor_clock_offset_s = 0.0;
  // From a sample's arrival to the publication of the first frame depicting it.
  LatencyHistogram sample_to_publish_ms;
  LatencyHistogram prediction_error_ml;
  std::uint64_t fits = 0, fits_failed = 0;
  std::vector<double> fit_weights;  // empty before the first fit
  int fit_steps = 0;
  double fit_rms_ml = 0.0;

  std::uint64_t samples_rejected() const {
    return rejected.total() + over_message_limit + tracker_rejected;
  }
  nlohmann::ordered_json to_json() const;
};

}  // namespace lungstream::server
