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
  j["matched_readers"] = {{"stream", matched_readers.stream},
                          {"keyframe", matched_readers.keyframe},
                          {"frame", matched_readers.frame}};
  j["rejected_control_messages"] = control.rejected;
  j["control"] = {{"received", control.received},
                  {"rejected", control.rejected},
                  {"keyframe_requests", control.keyframe_requests},
                  {"breathing_changes", control.breathing_changes},
                  {"other_streams", control.other_streams}};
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
