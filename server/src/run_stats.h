// What one run of the server did, for --stats-json (written at exit) and the
// periodic metrics. The key names are a contract: the integration tests and
// the benchmark read them.
//
// Keys: stream_id, deformer, mesh, vertices, triangles, rate_hz,
// keyframe_interval_frames, duration_s, frames_published, keyframes,
// forced_keyframes, frames_skipped, publish_errors, bytes_published,
// bytes_per_frame_mean, keyframe_bytes_mean, predicted_bytes_mean,
// deform_ms, quantize_ms, encode_ms, publish_ms, total_ms and
// frame_interval_jitter_ms, cpu_ms (each {mean, p50, p99, max}), breathing
// (breathing_stats.h), matched_readers
// {stream, keyframe, frame} at the end, rejected_control_messages, control
// {received, rejected, keyframe_requests, breathing_changes, breathing_applied,
// other_streams, rate_limited, total_rate_limited, duplicates, breathing_on_control,
// breathing_refused, breathing_coalesced, clients, clients_evicted,
// per_client [{writer, client_id, accepted, rate_limited, duplicates}]}, status
// {received, rejected, clients, clients_evicted, clients_reporting,
// presentation_delay_ms_max, checksum_failures}, dds {other_streams,
// rejected, lost, unseen} (what Cyclone dropped on the client-to-server
// readers, and the gaps in the writers' control seqs),
// http {responses, connections_refused, timeouts, oversized}, security
// {enabled, participants_discovered, participants_authenticated,
// participants_refused, participants_evicted} (counts with --security only;
// see participant_ledger.h for what refused means), time {received,
// rejected, rate_limited, replied, writers, writers_evicted} (the time
// requests, time_answers.h), clients [{client_id, presentation_delay_ms,
// clock_offset_ms, clock_uncertainty_ms, late_frames}] (each client's newest
// status, status_board.h).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "breathing_stats.h"
#include "control.h"
#include "control_receiver.h"
#include "http_endpoint.h"
#include "latency_histogram.h"
#include "lungstream/result.h"
#include "participant_ledger.h"
#include "status_board.h"
#include "stream_publisher.h"
#include "time_answers.h"

namespace lungstream::server {

struct RunStats {
  std::string stream_id, deformer, mesh;
  std::uint32_t vertices = 0, triangles = 0;
  double rate_hz = 0.0;
  std::uint32_t keyframe_interval_frames = 0;
  double duration_s = 0.0;

  std::uint64_t frames_published = 0, keyframes = 0, forced_keyframes = 0, frames_skipped = 0,
                publish_errors = 0;
  std::uint64_t bytes_published = 0, keyframe_bytes = 0;
  LatencyHistogram deform_ms, quantize_ms, encode_ms, publish_ms, total_ms;
  // The process's CPU time (all threads: the deformer's team, DDS) from a
  // frame's start (on the GPU: when its deformation was started ahead of its
  // slot) to its publication: the cost of a frame whatever else the machine
  // runs, where the stage times are wall-clock.
  LatencyHistogram cpu_ms;
  // |interval between frame starts - the scheduled interval|, in ms.
  LatencyHistogram frame_interval_jitter_ms;
  MatchedReaders matched_readers;
  ControlCounters control;
  std::vector<ClientControlCounts> control_clients;  // at the end
  StatusSummary status;
  TimeCounters time;
  std::vector<ClientPresentation> clients;  // seen within the status window
  DdsRefusals dds;
  BreathingStats breathing;  // the `breathing` object (breathing_stats.h)
  MetricsEndpoint::Counters http;
  std::optional<ParticipantCounts> participants;  // with DDS Security only

  nlohmann::ordered_json to_json() const;
};

// Writes to_json() to path (via a temporary file, renamed, so a reader never
// sees half a file). Error (io): the file cannot be written.
Status write_stats_json(const RunStats& stats, const std::string& path);

}  // namespace lungstream::server
