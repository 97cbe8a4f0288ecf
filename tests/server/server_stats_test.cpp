// The one statistics sink: what the log line, /metrics and --stats-json say
// comes from the same counts.
#include <gtest/gtest.h>

#include "server_stats.h"

namespace lungstream::server {
namespace {

ServerStats::PublishedFrame frame(std::size_t bytes, bool keyframe, bool forced = false) {
  ServerStats::PublishedFrame f;
  f.bytes = bytes;
  f.keyframe = keyframe;
  f.outside_schedule = forced;
  f.deform_ms = 2.0;
  f.encode_ms = 1.0;
  f.total_ms = 4.0;
  return f;
}

TEST(ServerStats, TheLogLineTheMetricsAndTheStatsFileAgree) {
  RunStats identity;
  identity.stream_id = "lung";
  identity.deformer = "cpu";
  identity.rate_hz = 30;
  ServerStats stats(identity);
  const auto start = ServerStats::Clock::now();
  stats.frame_published(frame(1000, true));
  stats.frame_published(frame(100, false));
  stats.publish_failed();
  stats.frame_published(frame(900, true, /*forced=*/true));
  ControlCounters control;
  control.received = 5;
  control.rejected = 1;
  control.keyframe_requests = 1;
  control.rate_limited = 1;
  StatusSummary status;
  status.clients_reporting = 2;
  DdsRefusals dds;
  dds.other_streams = 4;
  stats.observe({1, 2, 3}, control, status, dds, 7);

  const nlohmann::ordered_json json = stats.totals(1.5).to_json();
  EXPECT_EQ(json["frames_published"], 3);
  EXPECT_EQ(json["keyframes"], 2);
  EXPECT_EQ(json["forced_keyframes"], 1);
  EXPECT_EQ(json["publish_errors"], 1);
  EXPECT_EQ(json["frames_skipped"], 7);
  EXPECT_EQ(json["bytes_published"], 2000);
  EXPECT_EQ(json["duration_s"], 1.5);
  EXPECT_EQ(json["matched_readers"]["frame"], 3);
  EXPECT_EQ(json["control"]["received"], 5);
  EXPECT_EQ(json["control"]["rate_limited"], 1);
  EXPECT_EQ(json["control"]["other_streams"], 4);
  EXPECT_EQ(json["status"]["clients_reporting"], 2);
  EXPECT_EQ(json["dds"]["other_streams"], 4);

  const MetricsRegistry& m = stats.metrics();
  EXPECT_EQ(m.get("lungstream_server_frames_published_total"), 3);
  EXPECT_EQ(m.get("lungstream_server_keyframes_total"), 2);
  EXPECT_EQ(m.get("lungstream_server_forced_keyframes_total"), 1);
  EXPECT_EQ(m.get("lungstream_server_publish_errors_total"), 1);
  EXPECT_EQ(m.get("lungstream_server_frames_skipped_total"), 7);
  EXPECT_EQ(m.get("lungstream_server_bytes_published_total"), 2000);
  EXPECT_DOUBLE_EQ(m.get("lungstream_server_stage_seconds_total", {{"stage", "deform"}}), 0.006);
  EXPECT_EQ(m.get("lungstream_server_matched_readers", {{"topic", "lungstream/v1/frame"}}), 3);
  EXPECT_EQ(m.get("lungstream_server_control_messages_rejected_total"), 1);

  const std::string line = stats.interval_line(start + std::chrono::seconds(1));
  EXPECT_NE(line.find("3 frames in 1.0 s (2 keyframes; 3 in all, 1 forced, 7 skipped, 1 write errors)"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find("deform 2.00"), std::string::npos) << line;
  EXPECT_DOUBLE_EQ(m.get("lungstream_server_stage_mean_ms", {{"stage", "deform"}}), 2.0);
  // The next interval counts from here; the totals go on.
  EXPECT_EQ(stats.frames_this_interval(), 0u);
  stats.frame_published(frame(100, false));
  EXPECT_EQ(stats.frames_this_interval(), 1u);
  EXPECT_EQ(m.get("lungstream_server_frames_published_total"), 4);
}

}  // namespace
}  // namespace lungstream::server
