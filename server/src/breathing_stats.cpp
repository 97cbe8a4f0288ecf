#include "breathing_stats.h"

namespace lungstream::server {

nlohmann::ordered_json BreathingStats::to_json() const {
  auto percentiles = [](const LatencyHistogram& h) {
    return nlohmann::ordered_json{
        {"p50", h.percentile(0.5)}, {"p99", h.percentile(0.99)}, {"max", h.max()}};
  };
  nlohmann::ordered_json j;
  j["source"] = source;
  j["live"] = live;
  j["samples_received"] = samples_received;
  j["samples_rejected"] = samples_rejected();
  j["rejected"] = {{"not_finite", rejected.not_finite},
                   {"out_of_range", rejected.out_of_range},
                   {"empty", rejected.empty},
                   {"backwards", rejected.backwards},
                   {"duplicate", rejected.duplicate},
                   {"over_message_limit", over_message_limit},
                   {"tracker", tracker_rejected}};
  j["messages_rejected"] = messages_rejected;
  j["queue_dropped"] = queue_dropped;
  j["other_streams"] = other_streams;
  j["breaths_detected"] = breaths_detected;
  j["tidal_ml_last"] = tidal_ml_last;
  j["rate_bpm_last"] = rate_bpm_last;
  j["ie_ratio_last"] = ie_ratio_last;
  j["dropouts"] = dropouts;
  j["resumed"] = resumed;
  j["volume_clamped"] = volume_clamped;
  j["sensor_clock_offset_s"] = sensor_clock_offset_s;
  j["sample_to_publish_ms"] = percentiles(sample_to_publish_ms);
  j["prediction_error_ml"] = percentiles(prediction_error_ml);
  j["pv_fit"] = {{"fits", fits},
                 {"failed", fits_failed},
                 {"weights", fit_weights},
                 {"steps", fit_steps},
                 {"rms_ml", fit_rms_ml}};
  return j;
}

}  // namespace lungstream::server
