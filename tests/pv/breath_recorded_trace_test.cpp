// A recorded-style trace (breath_recorded_csv.h) written as CSV, read back
// through read_breath_trace_csv and followed by the tracker.
#include <gtest/gtest.h>

#include "breath_recorded_csv.h"
#include "breath_scratch_dir.h"
#include "lungstream/pv/breath_trace.h"
#include "lungstream/pv/breath_tracker.h"

namespace {

using namespace lungstream::pv;
using namespace lungstream::pv::testing;

TEST(BreathRecordedTrace, IsReadAndFollowedBreathByBreath) {
  const ScratchDir dir("lungstream-recorded");
  const SyntheticTrace made = recorded_style_trace(21);
  write_recorded_csv(dir / "trace.csv", made);

  const auto samples = read_breath_trace_csv(dir / "trace.csv");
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
