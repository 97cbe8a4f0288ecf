// The server's one statistics sink. The frame loop reports each event here
// once (a frame published or lost, a frame's start, what DDS and the control
// topic say), and all three outputs read the same counts: the periodic log
// line (interval_line), /metrics (metrics(), kept current after every event)
// and --stats-json (totals()).
//
// Contract: not thread-safe except metrics(), which the HTTP endpoint reads
// from its own thread (MetricsRegistry locks). Allocates at construction and
// for the log line.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "control.h"
#include "control_receiver.h"
#include "http_endpoint.h"
#include "metrics_registry.h"
#include "run_stats.h"
#include "stream_publisher.h"

namespace lungstream::server {

class ServerStats {
 public:
  using Clock = std::chrono::steady_clock;

  // What a run is, for the stats file and the info gauge (the counts in
  // `identity` are ignored).
  explicit ServerStats(RunStats identity);

  struct PublishedFrame {
    std::size_t bytes = 0;
    bool keyframe = false;
    bool outside_schedule = false;  // a forced keyframe (KeyframePolicy)
    // deform, quantize, encode, publish (handing it to DDS) and total, in ms.
    double deform_ms = 0, quantize_ms = 0, encode_ms = 0, publish_ms = 0, total_ms = 0;
    double cpu_ms = 0;  // process CPU time, all threads, for this frame
  };
  void frame_published(const PublishedFrame& frame);
  // A frame that did not reach DDS.
  void publish_failed();
  // |interval between this frame's start and the previous one's - the scheduled one|.
  void frame_started(double jitter_ms);
  // The state of the world after a frame.
  void observe(const MatchedReaders& readers, const ControlCounters& control,
               const StatusSummary& status, const DdsRefusals& dds, std::uint64_t frames_skipped);

  // What the time responder answered and refused.
  void time_observed(const TimeCounters& time);
  // Each client's newest status (the per-client gauges follow the list).
  void clients_observed(std::vector<ClientPresentation> clients);
  // What the metrics endpoint served and refused.
  void http_observed(const MetricsEndpoint::Counters& http);
  // What the live breathing source counted (its sample_to_publish_ms is ignored).
  void breathing_observed(const BreathingStats& breathing);
  // A frame depicting a new sample was published this long after the sample arrived.
  void sample_published(double ms);
  // With DDS Security: the remote participants authenticated and refused.
  void participants_observed(const ParticipantCounts& participants);

  // The log line of the interval since the last call (or the start), which
  // also updates the per-interval gauges; then starts the next interval.
  std::string interval_line(Clock::time_point now);
  std::uint64_t frames_this_interval() const;

  // Everything so far, for --stats-json; duration_s counts from `start`.
  RunStats totals(double duration_s) const;
  const RunStats& counts() const { return stats_; }
  MetricsRegistry& metrics() { return metrics_; }

 private:
  // The counts an interval is measured against.
  struct Mark {
    std::uint64_t frames = 0, keyframes = 0, bytes = 0;
    double stage_ms[5] = {0, 0, 0, 0, 0};
  };
  Mark mark() const;
  void export_counts();

  RunStats stats_;
  MetricsRegistry metrics_;
  Mark interval_mark_;
  Clock::time_point interval_start_ = Clock::now();
};

}  // namespace lungstream::server
