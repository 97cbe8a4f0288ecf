// BreathTracker on synthetic traces whose breaths are known: every whole
// breath found, its tidal volume within 3%, the volume steady under a leak.
#include "lungstream/pv/breath_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "breath_synthetic_trace.h"

namespace {

using lungstream::pv::Breath;
using lungstream::pv::BreathSample;
using lungstream::pv::BreathTracker;
using lungstream::pv::BreathTrackerOptions;
using lungstream::pv::Phase;
using lungstream::pv::SampleVerdict;
using namespace lungstream::pv::testing;

std::vector<Breath> track(const std::vector<BreathSample>& samples, BreathTracker& tracker) {
  std::vector<Breath> breaths;
  for (const auto& sample : samples) {
    EXPECT_EQ(tracker.add(sample), SampleVerdict::accepted) << sample.time_s;
    if (tracker.counters().breaths > breaths.size()) breaths.push_back(*tracker.last_breath());
  }
  return breaths;
}

std::vector<Breath> track(const std::vector<BreathSample>& samples) {
  BreathTracker tracker;
  return track(samples, tracker);
}

// Both lists side by side, for a failure's message.
std::string listed(const std::vector<Breath>& found, const std::vector<MadeBreath>& made) {
  std::string text;
  for (std::size_t i = 0; i < std::max(found.size(), made.size()); ++i) {
    text += std::to_string(i) + ":";
    if (i < made.size())
      text += " made " + std::to_string(made[i].start_s) + " " + std::to_string(made[i].tidal_ml);
    if (i < found.size())
      text += " found " + std::to_string(found[i].start_s) + " " +
              std::to_string(found[i].tidal_ml) + " leak " + std::to_string(found[i].leak_ml_s);
    text += "\n";
  }
  return text;
}

// The made breaths one for one: the same count, each breath's tidal volume
// within 3%, its start and its inspiratory time within timing_s (0.15 s: a
// few samples), its rate within rate_fraction.
void expect_found(const std::vector<Breath>& found, const std::vector<MadeBreath>& made,
                  double timing_s = 0.15, double rate_fraction = 0.03) {
  ASSERT_EQ(found.size(), made.size()) << listed(found, made);
  for (std::size_t i = 0; i < made.size(); ++i) {
    SCOPED_TRACE("breath " + std::to_string(i) + " made at " + std::to_string(made[i].start_s));
    EXPECT_NEAR(found[i].tidal_ml, made[i].tidal_ml, 0.03 * made[i].tidal_ml);
    EXPECT_NEAR(found[i].start_s, made[i].start_s, timing_s);
    const double made_rate = 60.0 / (made[i].inhale_s + made[i].exhale_s);
    EXPECT_NEAR(found[i].rate_bpm(), made_rate, rate_fraction * made_rate);
    EXPECT_NEAR(found[i].inhale_s, made[i].inhale_s, timing_s);
  }
}

std::vector<SyntheticBreath> regular_breaths(int count) {
  return std::vector<SyntheticBreath>(static_cast<std::size_t>(count), SyntheticBreath{});
}

TEST(BreathTracker, FindsEveryRegularBreathOfANoisyFlow) {
  TraceOptions options;
  options.flow_noise_ml_s = 15.0;
  const auto trace = make_trace(regular_breaths(20), options);
  expect_found(track(trace.samples), trace.breaths);
}

TEST(BreathTracker, FollowsAChangingRateDepthAndIeBreathByBreath) {
  TraceOptions options;
  options.flow_noise_ml_s = 15.0;
  options.spacing_jitter = 0.4;
  const auto trace = make_trace(irregular_breaths(60, 7), options);
  expect_found(track(trace.samples), trace.breaths);
}

// Until a whole breath has measured it, a leak larger than the late expiratory
// flow lifts the end of expiration: the first breaths may be misplaced.
template <typename T>
std::vector<T> starting_after(const std::vector<T>& breaths, double time_s) {
  std::vector<T> later;
  for (const auto& b : breaths)
    if (b.start_s > time_s) later.push_back(b);
  return later;
}

TEST(BreathTracker, ALeakDoesNotDriftTheVolumeOverMinutes) {
  TraceOptions options;
  options.flow_noise_ml_s = 15.0;
  options.leak_ml_s = 80.0;  // 4.8 L/min, a mask leak
  options.leak_swing_ml_s = 15.0;
  const auto trace = make_trace(irregular_breaths(80, 3), options);  // about 5 minutes
  ASSERT_GT(trace.samples.back().time_s, 240.0);

  // The flow integrated as it is gains litres: that is what is to be removed.
  double raw = 0.0;
  for (std::size_t i = 1; i < trace.samples.size(); ++i)
    raw += 0.5 * (*trace.samples[i].flow_ml_s + *trace.samples[i - 1].flow_ml_s) *
           (trace.samples[i].time_s - trace.samples[i - 1].time_s);
  EXPECT_GT(raw, 20'000.0);

  BreathTracker tracker;
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
  std::vector<Breath> found;
  for (const auto& sample : trace.samples) {
    ASSERT_EQ(tracker.add(sample), SampleVerdict::accepted);
    if (tracker.counters().breaths > found.size()) found.push_back(*tracker.last_breath());
    if (sample.time_s > 20.0) {
      lowest = std::min(lowest, tracker.state().volume_ml);
      highest = std::max(highest, tracker.state().volume_ml);
    }
  }
  expect_found(starting_after(found, 12.0), starting_after(trace.breaths, 12.0));
  // After the first breaths the volume above end-expiration stays between a
  // little below zero and the deepest breath (650 ml): no drift.
  EXPECT_GT(lowest, -50.0);
  EXPECT_LT(highest, 650.0 * 1.03);
  const double leak_now =
      80.0 + 15.0 * std::sin(2 * std::numbers::pi * trace.samples.back().time_s / 60.0);
  EXPECT_NEAR(tracker.estimates().leak_ml_s, leak_now, 10.0);
}

TEST(BreathTracker, TakesSighsAndPausesAsTheyCome) {
  auto breaths = regular_breaths(16);
  breaths[4].tidal_ml = 1500.0;  // a sigh: deep and slow
  breaths[4].inhale_s = 2.5;
  breaths[4].exhale_s = 4.0;
  breaths[7].end_inspiratory_pause_s = 1.0;
  breaths[9].end_expiratory_pause_s = 6.0;  // an apnoea
  breaths[12].end_expiratory_pause_s = 0.8;
  TraceOptions options;
  options.flow_noise_ml_s = 15.0;
  options.leak_ml_s = 30.0;
  const auto trace = make_trace(breaths, options);
  expect_found(track(trace.samples), trace.breaths);
}

TEST(BreathTracker, CountsBothBreathsOfADoubleTrigger) {
  auto breaths = regular_breaths(14);
  breaths[5].exhale_s = 0.6;  // the ventilator triggers again before the lung emptied
  breaths[5].end_ml = 250.0;
  breaths[6].tidal_ml = 300.0;
  const auto trace = make_trace(breaths, TraceOptions{});
  // The stacked pair's own leaks (one gains 250 ml, the next loses it) are
  // outliers against the breaths around them, so both are measured with the
  // median leak, and the count and volumes stay right.
  BreathTracker tracker;
  expect_found(track(trace.samples, tracker), trace.breaths);
  EXPECT_NEAR(tracker.estimates().leak_ml_s, 0.0, 2.0);
}

TEST(BreathTracker, ADropoutLosesOnlyTheBreathsItCuts) {
  TraceOptions options;
  options.flow_noise_ml_s = 15.0;
  options.leak_ml_s = 25.0;
  const auto breaths = regular_breaths(24);
  // Gaps in the middle of the inhalations of breaths 6 and 15 (4 s periods),
  // after the inhalation was confirmed (which completes the breath before).
  options.gaps = {{6 * 4.0 + 0.6, 6 * 4.0 + 1.5}, {15 * 4.0 + 0.6, 15 * 4.0 + 3.2}};
  const auto trace = make_trace(breaths, options);
  BreathTracker tracker;
  const auto found = track(trace.samples, tracker);
  EXPECT_EQ(tracker.counters().dropouts, 2u);
  std::vector<MadeBreath> whole;
  for (const auto& made : trace.breaths) {
    bool cut = false;
    for (const auto& [from, to] : options.gaps)
      cut = cut || (made.start_s < to && made.start_s + made.inhale_s + made.exhale_s > from);
    if (!cut) whole.push_back(made);
  }
  ASSERT_EQ(whole.size(), trace.breaths.size() - 2);
  expect_found(found, whole);
}

TEST(BreathTracker, SegmentsAVolumeSignalByItsOwnSlopeDespiteDrift) {
  TraceOptions options;
  options.flow = false;
  options.rate_hz = 1000.0;
  options.volume_noise_ml = 0.3;     // 1 ml on each sample at 1 kHz
  options.volume_drift_ml_s = -6.0;  // a spirometer losing 360 ml a minute
  const auto trace = make_trace(irregular_breaths(30, 11), options);
  expect_found(track(trace.samples), trace.breaths);
}

TEST(BreathTracker, FollowsTracesFromTenHertzToOneKilohertz) {
  for (double rate : {10.0, 25.0, 1000.0}) {
    SCOPED_TRACE(rate);
    TraceOptions options;
    options.rate_hz = rate;
    options.flow_noise_ml_s = 15.0;
    options.spacing_jitter = 0.3;
    const auto trace = make_trace(irregular_breaths(20, 5), options);
    // At 10 Hz a turning point is known to a sample, 0.1 s.
    const bool slow = rate < 20.0;
    expect_found(track(trace.samples), trace.breaths, slow ? 0.2 : 0.15, slow ? 0.06 : 0.03);
  }
}

TEST(BreathTracker, RefusesBadSamplesCountsThemAndKeepsFollowing) {
  TraceOptions options;
  options.flow_noise_ml_s = 15.0;
  const auto trace = make_trace(regular_breaths(12), options);
  BreathTracker tracker;
  std::vector<Breath> found;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < trace.samples.size(); ++i) {
    const BreathSample& sample = trace.samples[i];
    ASSERT_EQ(tracker.add(sample), SampleVerdict::accepted);
    if (tracker.counters().breaths > found.size()) found.push_back(*tracker.last_breath());
    if (i % 50 != 0) continue;
    const double volume_before = tracker.state().volume_ml;
    BreathSample bad = sample;
    bad.time_s += 0.001;
    bad.flow_ml_s = nan;
    EXPECT_EQ(tracker.add(bad), SampleVerdict::not_finite);
    bad.flow_ml_s = 1e6;
    EXPECT_EQ(tracker.add(bad), SampleVerdict::out_of_range);
    bad.flow_ml_s.reset();
    bad.volume_ml = 2400.0;  // not the signal followed
    EXPECT_EQ(tracker.add(bad), SampleVerdict::missing_signal);
    EXPECT_EQ(tracker.add(sample), SampleVerdict::not_after_previous);  // a duplicate
    BreathSample earlier = sample;
    earlier.time_s -= 0.5;
    EXPECT_EQ(tracker.add(earlier), SampleVerdict::not_after_previous);
    BreathSample nan_time = sample;
    nan_time.time_s = nan;
    EXPECT_EQ(tracker.add(nan_time), SampleVerdict::not_finite);
    EXPECT_EQ(tracker.state().volume_ml, volume_before);
    EXPECT_EQ(tracker.state().time_s, sample.time_s);
  }
  expect_found(found, trace.breaths);
  const auto& counters = tracker.counters();
  const std::uint64_t rounds = (trace.samples.size() + 49) / 50;
  EXPECT_EQ(counters.accepted, trace.samples.size());
  EXPECT_EQ(counters.not_finite, 2 * rounds);
  EXPECT_EQ(counters.out_of_range, rounds);
  EXPECT_EQ(counters.missing_signal, rounds);
  EXPECT_EQ(counters.not_after_previous, 2 * rounds);
  EXPECT_EQ(counters.dropouts, 0u);
}

TEST(BreathTracker, RefusesASampleWithoutFlowOrVolume) {
  BreathTracker tracker;
  BreathSample pressure_only;
  pressure_only.pressure_cmh2o = 5.0;
  EXPECT_EQ(tracker.add(pressure_only), SampleVerdict::missing_signal);
  EXPECT_EQ(tracker.counters().accepted, 0u);
  EXPECT_FALSE(tracker.state().following);
}

TEST(BreathTracker, EstimatesTheLastBreathsAndCarriesTheFrc) {
  auto breaths = regular_breaths(12);
  for (std::size_t i = 8; i < breaths.size(); ++i) {  // the last four: 20/min, I:E 1:1, 400 ml
    breaths[i].tidal_ml = 400.0;
    breaths[i].inhale_s = 1.5;
    breaths[i].exhale_s = 1.5;
  }
  BreathTrackerOptions options;
  options.frc_ml = 2400.0;
  BreathTracker tracker(options);
  EXPECT_EQ(tracker.estimates().breaths, 0);
  const auto trace = make_trace(breaths, TraceOptions{});
  double deepest = 0.0;
  for (const auto& sample : trace.samples) {
    ASSERT_EQ(tracker.add(sample), SampleVerdict::accepted);
    const auto& state = tracker.state();
    if (state.following) {
      ASSERT_TRUE(state.lung_volume_ml.has_value());
      EXPECT_DOUBLE_EQ(*state.lung_volume_ml, 2400.0 + state.volume_ml);
      deepest = std::max(deepest, *state.lung_volume_ml);
    }
  }
  EXPECT_NEAR(deepest, 2900.0, 15.0);
  // The closing inhalation completed the last breath, so all four are in.
  const auto estimates = tracker.estimates();
  EXPECT_EQ(estimates.breaths, 4);
  EXPECT_NEAR(estimates.tidal_ml, 400.0, 12.0);
  EXPECT_NEAR(estimates.breaths_per_min, 20.0, 0.6);
  EXPECT_NEAR(estimates.ie_ratio, 1.0, 0.15);
  EXPECT_EQ(estimates.frc_ml, 2400.0);
  EXPECT_EQ(tracker.state().phase, Phase::inhale);
}

TEST(BreathTracker, ReportsThePhaseOfEachSample) {
  TraceOptions options;
  options.flow_noise_ml_s = 15.0;
  const auto trace = make_trace(regular_breaths(10), options);
  BreathTracker tracker;
  std::size_t checked = 0, wrong = 0;
  for (const auto& sample : trace.samples) {
    ASSERT_EQ(tracker.add(sample), SampleVerdict::accepted);
    if (!tracker.state().following) continue;
    // Away from the turning points (the phase is confirmed once the volume
    // moved 75 ml and 0.2 s passed) it is the made one: inhaling the first
    // third of each 4 s breath.
    const double into = std::fmod(sample.time_s, 4.0);
    if (into < 0.4 || (into > 1.33 && into < 1.8)) continue;
    ++checked;
    wrong += tracker.state().phase != (into < 1.33 ? Phase::inhale : Phase::exhale);
  }
  EXPECT_GT(checked, 2000u);
  EXPECT_EQ(wrong, 0u);
}

TEST(BreathTracker, ValidatesItsOptions) {
  EXPECT_TRUE(BreathTracker::validate({}).ok());
  BreathTrackerOptions options;
  options.turning_band_ml = 50.0;
  EXPECT_NE(BreathTracker::validate(options).error().message.find("turning_band_ml"),
            std::string::npos);
  options = {};
  options.estimate_breaths = 0;
  EXPECT_NE(BreathTracker::validate(options).error().message.find("estimate_breaths"),
            std::string::npos);
  options = {};
  options.max_gap_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(BreathTracker::validate(options).ok());
}

}  // namespace
