#include "run_stats.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace lungstream::server {
namespace {

nlohmann::ordered_json summary(const LatencyHistogram& h) {
  return {{"mean", h.mean()},
          {"p50", h.percentile(0.5)},
          {"p99", h.percentile(0.99)},
          {"max", h.max()}};
}

double ratio(std::uint64_t a, std::uint64_t b) {
  return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
}

}  // namespace

nlohmann::ordered_json RunStats::to_json() const {
  nlohmann::ordered_json j;
  j["stream_id"] = stream_id;
  j["deformer"] = deformer;
  j["mesh"] = mesh;
  j["vertices"] = vertices;
  j["triangles"] = triangles;
  j["rate_hz"] = rate_hz;
  j["keyframe_interval_frames"] = keyframe_interval_frames;
  j["duration_s"] = duration_s;
  j["frames_published"] = frames_published;
  j["keyframes"] = keyframes;
  j["forced_keyframes"] = forced_keyframes;
  j["frames_skipped"] = frames_skipped;
  j["publish_errors"] = publish_errors;
  j["bytes_published"] = bytes_published;
  j["bytes_per_frame_mean"] = ratio(bytes_published, frames_published);
  j["keyframe_bytes_mean"] = ratio(keyframe_bytes, keyframes);
  j["predicted_bytes_mean"] = ratio(bytes_published - keyframe_bytes, frames_published - keyframes);
  j["deform_ms"] = summary(deform_ms);
  j["quantize_ms"] = summary(quantize_ms);
  j["encode_ms"] = summary(encode_ms);
  j["publish_ms"] = summary(publish_ms);
  j["total_ms"] = summary(total_ms);
  j["cpu_ms"] = summary(cpu_ms);
  j["frame_interval_jitter_ms"] = summary(frame_interval_jitter_ms);
  j["breathing"] = breathing.to_json();
  j["matched_readers"] = {{"stream", matched_readers.stream},
                          {"keyframe", matched_readers.keyframe},
                          {"frame", matched_readers.frame}};
  j["rejected_control_messages"] = control.rejected;
  nlohmann::ordered_json per_client = nlohmann::ordered_json::array();
  for (const ClientControlCounts& c : control_clients)
    per_client.push_back({{"writer", c.writer},
                          {"client_id", c.client_id},
                          {"accepted", c.accepted},
                          {"rate_limited", c.rate_limited},
                          {"duplicates", c.duplicates}});
  j["control"] = {{"received", control.received},
                  {"rejected", control.rejected},
                  {"keyframe_requests", control.keyframe_requests},
                  {"breathing_changes", control.breathing_changes},
                  {"breathing_applied", control.breathing_applied},
                  {"other_streams", control.other_streams + dds.other_streams},
                  {"rate_limited", control.rate_limited},
                  {"total_rate_limited", control.total_rate_limited},
                  {"duplicates", control.duplicates},
                  {"breathing_on_control", control.breathing_on_control},
                  {"breathing_refused", control.breathing_refused},
                  {"breathing_coalesced", control.breathing_coalesced},
                  {"clients", control.clients},
                  {"clients_evicted", control.clients_evicted},
                  {"per_client", per_client}};
  j["status"] = {{"received", status.received},
                 {"rejected", status.rejected},
                 {"clients", status.clients},
                 {"clients_evicted", status.clients_evicted},
                 {"clients_reporting", status.clients_reporting},
                 {"presentation_delay_ms_max", status.presentation_delay_ms_max},
                 {"checksum_failures", status.checksum_failures}};
  j["time"] = {{"received", time.received},
               {"rejected", time.rejected},
               {"rate_limited", time.rate_limited},
               {"replied", time.replied},
               {"writers", time.writers},
               {"writers_evicted", time.writers_evicted}};
  nlohmann::ordered_json presenting = nlohmann::ordered_json::array();
  for (const ClientPresentation& c : clients)
    presenting.push_back({{"client_id", c.client_id},
                          {"presentation_delay_ms", c.presentation_delay_ms},
                          {"clock_offset_ms", c.clock_offset_ms},
                          {"clock_uncertainty_ms", c.clock_uncertainty_ms},
                          {"late_frames", c.late_frames}});
  j["clients"] = presenting;
  j["dds"] = {{"other_streams", dds.other_streams},
              {"rejected", dds.rejected},
              {"lost", dds.lost},
              {"unseen", dds.unseen}};
  j["http"] = {{"responses", http.responses},
               {"connections_refused", http.connections_refused},
               {"timeouts", http.timeouts},
               {"oversized", http.oversized}};
  j["security"] = {{"enabled", participants.has_value()}};
  if (participants) {
    j["security"]["participants_discovered"] = participants->discovered;
    j["security"]["participants_authenticated"] = participants->authenticated;
    j["security"]["participants_refused"] = participants->refused;
    j["security"]["participants_evicted"] = participants->evicted;
  }
  return j;
}

Status write_stats_json(const RunStats& stats, const std::string& path) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) return io_error(path + ": cannot write the stats file (--stats-json)");
    out << stats.to_json().dump(2) << '\n';
    out.flush();
    if (!out) return io_error(path + ": write failed (--stats-json)");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    return io_error(path + ": cannot write the stats file: " + ec.message());
  }
  return Ok{};
}

}  // namespace lungstream::server
