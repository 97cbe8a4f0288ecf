// A recorded-style trace: what a ventilator or a patient simulator exports
// (flow in L/min at an irregular ~50 Hz, printed to four significant digits,
// airway pressure alongside, a comment header), written as CSV, read back
// through read_breath_trace_csv and followed by the tracker.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "breath_synthetic_trace.h"
#include "lungstream/pv/breath_trace.h"
#include "lungstream/pv/breath_tracker.h"

namespace {

namespace fs = std::filesystem;
using namespace lungstream::pv;
using namespace lungstream::pv::testing;

// Writes the trace as a device would: L/min, a pressure from the
// single-compartment equation (PEEP 5, C 50 ml/cmH2O, R 10 cmH2O s/L).
void write_recorded_csv(const fs::path& path, const SyntheticTrace& trace) {
  std::ofstream out(path);
  out << "# exported by a patient simulator, 50 Hz\n"
      << "time_s,flow_l_min,pressure_cmh2o\n";
  double volume_ml = 0.0;
  double previous_s = trace.samples.front().time_s, previous_flow = 0.0;
  char row[96];
  for (const auto& sample : trace.samples) {
    const double flow = *sample.flow_ml_s;
    volume_ml += 0.5 * (flow + previous_flow) * (sample.time_s - previous_s);
    previous_s = sample.time_s;
    previous_flow = flow;
    const double pressure = 5.0 + volume_ml / 50.0 + 10.0 * flow / 1000.0;
    std::snprintf(row, sizeof row, "%.3f,%.4g,%.3g\n", sample.time_s, flow * 60.0 / 1000.0,
                  pressure);
    out << row;
  }
}

TEST(BreathRecordedTrace, IsReadAndFollowedBreathByBreath) {
  const fs::path path =
      fs::temp_directory_path() / ("lungstream-recorded-" + std::to_string(::getpid()) + ".csv");
  auto breaths = irregular_breaths(24, 21);
  breaths[9].tidal_ml = 1200.0;  // a sigh
  breaths[9].inhale_s = 2.2;
  breaths[15].end_expiratory_pause_s = 2.0;
  TraceOptions options;
  options.rate_hz = 50.0;
  options.spacing_jitter = 0.2;
  options.flow_noise_ml_s = 10.0;
  options.leak_ml_s = 20.0;
  const SyntheticTrace made = make_trace(breaths, options);
  write_recorded_csv(path, made);

  const auto samples = read_breath_trace_csv(path);
  fs::remove(path);
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  ASSERT_EQ(samples->size(), made.samples.size());
  EXPECT_TRUE((*samples)[0].pressure_cmh2o.has_value());

  BreathTracker tracker;
  std::vector<Breath> found;
  for (const auto& sample : *samples) {
    ASSERT_EQ(tracker.add(sample), SampleVerdict::accepted);
    if (tracker.counters().breaths > found.size()) found.push_back(*tracker.last_breath());
  }
  ASSERT_EQ(found.size(), made.breaths.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    SCOPED_TRACE("breath " + std::to_string(i));
    EXPECT_NEAR(found[i].tidal_ml, made.breaths[i].tidal_ml, 0.03 * made.breaths[i].tidal_ml);
    EXPECT_NEAR(found[i].start_s, made.breaths[i].start_s, 0.15);
  }
}

}  // namespace
