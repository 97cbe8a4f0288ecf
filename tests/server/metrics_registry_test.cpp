#include "metrics_registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace lungstream::server {
namespace {

TEST(MetricsRegistry, WritesTheTextExpositionFormat) {
  MetricsRegistry m;
  m.declare("lungstream_server_frames_published_total", MetricsRegistry::Type::counter, "Frames");
  m.declare("lungstream_server_matched_readers", MetricsRegistry::Type::gauge,
            "Readers\nper topic");
  m.declare("lungstream_server_unset", MetricsRegistry::Type::gauge, "Never set");
  m.add("lungstream_server_frames_published_total", 3);
  m.add("lungstream_server_frames_published_total", 2);
  m.set("lungstream_server_matched_readers", 2, {{"topic", "lungstream/v1/frame"}});
  m.set("lungstream_server_matched_readers", 1, {{"topic", "a\"b\\c\nd"}});
  EXPECT_EQ(m.get("lungstream_server_frames_published_total"), 5);
  EXPECT_EQ(m.exposition(),
            "# HELP lungstream_server_frames_published_total Frames\n"
            "# TYPE lungstream_server_frames_published_total counter\n"
            "lungstream_server_frames_published_total 5\n"
            "# HELP lungstream_server_matched_readers Readers\\nper topic\n"
            "# TYPE lungstream_server_matched_readers gauge\n"
            "lungstream_server_matched_readers{topic=\"lungstream/v1/frame\"} 2\n"
            "lungstream_server_matched_readers{topic=\"a\\\"b\\\\c\\nd\"} 1\n"
            "# HELP lungstream_server_unset Never set\n"
            "# TYPE lungstream_server_unset gauge\n"
            "lungstream_server_unset 0\n");
}

TEST(MetricsRegistry, ProgrammingErrorsThrow) {
  MetricsRegistry m;
  EXPECT_THROW(m.declare("2fast", MetricsRegistry::Type::gauge, ""), std::invalid_argument);
  EXPECT_THROW(m.declare("a-b", MetricsRegistry::Type::gauge, ""), std::invalid_argument);
  m.declare("ok", MetricsRegistry::Type::gauge, "");
  EXPECT_THROW(m.declare("ok", MetricsRegistry::Type::gauge, ""), std::invalid_argument);
  EXPECT_THROW(m.set("never_declared", 1), std::invalid_argument);
  EXPECT_THROW(m.set("ok", 1, {{"bad-label", "x"}}), std::invalid_argument);
}

TEST(MetricsRegistry, SetAllReplacesAFamilysSeriesSoGoneClientsDisappear) {
  MetricsRegistry m;
  m.declare("lungstream_server_client_late_frames", MetricsRegistry::Type::gauge, "Late");
  m.set_all("lungstream_server_client_late_frames",
            {{{{"client_id", "a"}}, 1}, {{{"client_id", "b\"x"}}, 2}});
  EXPECT_EQ(m.get("lungstream_server_client_late_frames", {{"client_id", "a"}}), 1);
  m.set_all("lungstream_server_client_late_frames", {{{{"client_id", "c"}}, 3}});
  EXPECT_EQ(m.exposition(),
            "# HELP lungstream_server_client_late_frames Late\n"
            "# TYPE lungstream_server_client_late_frames gauge\n"
            "lungstream_server_client_late_frames{client_id=\"c\"} 3\n");
  EXPECT_THROW(m.set_all("lungstream_server_client_late_frames", {{{{"bad-label", "x"}}, 1}}),
               std::invalid_argument);
}

TEST(MetricsRegistry, ValuesFormatAsPrometheusExpects) {
  EXPECT_EQ(format_metric_value(0), "0");
  EXPECT_EQ(format_metric_value(1234567), "1234567");
  EXPECT_EQ(format_metric_value(0.25), "0.25");
  EXPECT_EQ(format_metric_value(std::nan("")), "NaN");
  EXPECT_EQ(format_metric_value(HUGE_VAL), "+Inf");
  EXPECT_EQ(format_metric_value(-HUGE_VAL), "-Inf");
}

}  // namespace
}  // namespace lungstream::server
