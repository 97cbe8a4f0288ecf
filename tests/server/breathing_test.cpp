// The live breathing pieces against friendly and hostile samples: the
// sample check, the sensor clock, the bounded queue, and LiveBreathing's
// hand-over to the model and back. Labelled `untrusted` (samples come from
// the network): CI runs it again under ASan and UBSan.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "breath_queue.h"
#include "breath_sample_check.h"
#include "live_breathing.h"
#include "sensor_clock.h"

namespace lungstream::server {
namespace {

pv::BreathSample volume_at(double t, double volume) {
  pv::BreathSample s;
  s.time_s = t;
  s.volume_ml = volume;
  return s;
}

// 500 ml at 15 breaths a minute, from end-expiration (0) up and back.
double breathing_ml(double t) { return 250.0 * (1.0 - std::cos(2 * std::numbers::pi * t / 4.0)); }

TEST(SampleCheck, RejectsEachKindOfBadSampleAndCountsIt) {
  SampleCheck check;
  EXPECT_EQ(check.check(volume_at(1.0, 10)), SampleVerdict::accepted);
  EXPECT_EQ(check.check(volume_at(1.0, 11)), SampleVerdict::duplicate);
  EXPECT_EQ(check.check(volume_at(0.5, 11)), SampleVerdict::backwards);
  EXPECT_EQ(check.check(volume_at(2.0, std::numeric_limits<double>::quiet_NaN())),
            SampleVerdict::not_finite);
  EXPECT_EQ(check.check(volume_at(std::numeric_limits<double>::infinity(), 1)),
            SampleVerdict::not_finite);
  EXPECT_EQ(check.check(volume_at(2.0, 1e6)), SampleVerdict::out_of_range);
  pv::BreathSample pressure_only;
  pressure_only.time_s = 2.0;
  pressure_only.pressure_cmh2o = 5;
  EXPECT_EQ(check.check(pressure_only), SampleVerdict::empty);
  pv::BreathSample flood_flow = volume_at(2.0, 1);
  flood_flow.flow_ml_s = -1e5;
  EXPECT_EQ(check.check(flood_flow), SampleVerdict::out_of_range);
  // The rejected ones changed nothing: the next later sample passes.
  EXPECT_EQ(check.check(volume_at(1.5, 12)), SampleVerdict::accepted);
  const SampleRejections& r = check.rejections();
  EXPECT_EQ(r.duplicate, 1u);
  EXPECT_EQ(r.backwards, 1u);
  EXPECT_EQ(r.not_finite, 2u);
  EXPECT_EQ(r.out_of_range, 2u);
  EXPECT_EQ(r.empty, 1u);
  EXPECT_EQ(r.total(), 7u);
}

TEST(SensorClock, TakesTheLeastDelayedSampleAndStaysMonotone) {
  SensorClock clock;
  // Sensor time 10 s arrives 5 ms late at server 1000 s; later ones with less delay.
  const std::int64_t s = 1'000'000'000;
  EXPECT_EQ(clock.map(10.0, 1000 * s + 5'000'000), 1000 * s + 5'000'000);
  EXPECT_EQ(clock.map(10.01, 1000 * s + 15'000'000), 1000 * s + 15'000'000);
  // 1 ms of delay: the offset drops by 4 ms, but the mapping does not go back.
  const std::int64_t third = clock.map(10.02, 1000 * s + 21'000'000);
  EXPECT_GE(third, 1000 * s + 15'000'000);
  EXPECT_EQ(*clock.offset_ns(), 1000 * s + 21'000'000 - 10'020'000'000);
  // Never after the arrival.
  EXPECT_LE(clock.map(10.03, 1000 * s + 31'000'000), 1000 * s + 31'000'000);
}

TEST(BreathQueue, AFloodDropsTheOldestAndCountsThem) {
  BreathQueue queue(4);
  for (int i = 0; i < 10; ++i) queue.push({i, {}, volume_at(i, 0)});
  std::vector<TimedSample> out;
  queue.drain(out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out.front().time_ns, 6);
  EXPECT_EQ(out.back().time_ns, 9);
  EXPECT_EQ(queue.dropped(), 6u);
  queue.drain(out);
  EXPECT_TRUE(out.empty());
}

class Live : public ::testing::Test {
 protected:
  static constexpr std::int64_t kOrigin = 1'700'000'000'000'000'000;
  static constexpr double kFrameS = 1.0 / 60.0;

  static std::int64_t ns(double s) { return kOrigin + static_cast<std::int64_t>(std::llround(s * 1e9)); }

  LiveBreathingOptions options() const {
    LiveBreathingOptions o;
    o.dropout_s = 0.5;
    return o;
  }

  // Runs frames from t0 to t1, feeding 100 Hz samples of breathing_ml while
  // `sensor_on(t)`; returns the depicted volumes.
  template <typename On>
  std::vector<DepictedBreath> run(LiveBreathing& live, double t0, double t1, On sensor_on) {
    std::vector<DepictedBreath> out;
    for (double t = t0; t < t1; t += kFrameS) {
      for (; next_sample_s_ <= t; next_sample_s_ += 0.01)
        if (sensor_on(next_sample_s_))
          live.add({ns(next_sample_s_), {}, volume_at(next_sample_s_, breathing_ml(next_sample_s_))});
      out.push_back(live.depict(ns(t)));
    }
    return out;
  }

  static double max_step(const std::vector<DepictedBreath>& frames, std::size_t from, std::size_t to) {
    double step = 0;
    for (std::size_t i = from + 1; i < to; ++i)
      step = std::max(step, std::abs(frames[i].sample.volume_ml - frames[i - 1].sample.volume_ml));
    return step;
  }

  double next_sample_s_ = 0.0;
};

TEST_F(Live, TheMeshFollowsTheMeasuredVolumeAboveEndExpiration) {
  LiveBreathing live(options(), kOrigin);
  const auto frames = run(live, 0, 12, [](double) { return true; });
  int checked = 0;
  for (const DepictedBreath& f : frames) {
    if (!f.live) continue;
    const double t = static_cast<double>(f.depicts_time_ns - kOrigin) / 1e9;
    // The tracker follows from the first end-expiration (t = 4 s, confirmed
    // a few hundred ms later); then the start-up model's difference fades
    // (at most 200 ml/s).
    if (t < 7.5) continue;
    EXPECT_NEAR(f.sample.volume_ml, 2400 + breathing_ml(t), 2.0) << "t " << t;
    ++checked;
  }
  EXPECT_GT(checked, 250);
  EXPECT_GE(live.tracker().counters().breaths, 1u);  // 4 to 8 s; the next ends at 12 s
  EXPECT_EQ(live.counts().dropouts, 0u);
}

TEST_F(Live, ASilentSensorHandsOverToTheModelAndBackWithoutAJump) {
  LiveBreathing live(options(), kOrigin);
  // Silent from 9.3 s (mid-inhalation) to 15 s.
  const auto frames = run(live, 0, 24, [](double t) { return t < 9.3 || t >= 15.0; });
  EXPECT_EQ(live.counts().dropouts, 1u);
  EXPECT_EQ(live.counts().resumed, 2u);  // the first following counts too
  EXPECT_TRUE(live.following_signal());
  // One frame's largest normal change, in the first 9 s of the signal.
  const std::size_t start = static_cast<std::size_t>(4.5 / kFrameS);
  const std::size_t silent = static_cast<std::size_t>(9.3 / kFrameS);
  const double normal = max_step(frames, start, silent);
  EXPECT_GT(normal, 5.0);
  // The model's own largest change, in the middle of the silence.
  auto frame_at = [](double t) { return static_cast<std::size_t>(t / kFrameS); };
  const double model = max_step(frames, frame_at(10.2), frame_at(14.8));
  // The hand-over (detected 0.5 s into the silence) and the hand-back add
  // nothing beyond the larger of the two.
  const double allowed = 1.05 * std::max(normal, model);
  EXPECT_LE(max_step(frames, silent - 1, frame_at(10.2)), allowed);
  EXPECT_LE(max_step(frames, frame_at(14.8), frames.size()), allowed);
  bool model_frames = false;
  for (std::size_t i = silent; i < frames.size(); ++i) model_frames = model_frames || !frames[i].live;
  EXPECT_TRUE(model_frames);
  for (std::size_t i = 1; i < frames.size(); ++i)
    EXPECT_GE(frames[i].depicts_time_ns, frames[i - 1].depicts_time_ns);
}

TEST_F(Live, PredictionsAreComparedWithTheVolumeThatArrives) {
  LiveBreathingOptions o = options();
  o.predict_ms = 50;
  LiveBreathing live(o, kOrigin);
  const auto frames = run(live, 0, 12, [](double) { return true; });
  const LatencyHistogram& error = live.prediction_error_ml();
  EXPECT_GT(error.count(), 300u);
  // 50 ms ahead on a 500 ml sine of 4 s: a linear step misses by at most about
  // a ml in the curve, more at the baseline resets of end-expiration.
  EXPECT_LT(error.percentile(0.5), 5.0);
  const DepictedBreath& last = frames.back();
  EXPECT_TRUE(last.live);
}

// Without a pressure from the sensor, a frame's pressure is on the PV loop's
// branch of its measured phase: above the exhalation's at the same volume.
TEST_F(Live, APressureOnTheBranchOfTheMeasuredPhaseDrawsTheLoop) {
  LiveBreathing live(options(), kOrigin);
  const auto frames = run(live, 0, 12, [](double) { return true; });
  const pv::MechanicsParameters& m = LiveBreathingOptions{}.patient.mechanics;
  int inhale = 0, exhale = 0;
  for (const DepictedBreath& f : frames) {
    const double t = static_cast<double>(f.depicts_time_ns - kOrigin) / 1e9;
    if (!f.live || t < 8.5 || t > 11.5) continue;  // one whole breath, 8 to 12 s
    const double elastic = (f.sample.volume_ml - 2400.0) / m.compliance_ml_per_cmh2o + m.peep_cmh2o;
    if (f.sample.phase == pv::Phase::inhale) {
      EXPECT_GE(f.sample.pressure_cmh2o, elastic - 1e-9) << "t " << t;
      inhale += f.sample.pressure_cmh2o > elastic + 0.1;
    } else {
      EXPECT_LE(f.sample.pressure_cmh2o, elastic + 1e-9) << "t " << t;
      exhale += f.sample.pressure_cmh2o < elastic - 0.1;
    }
  }
  EXPECT_GT(inhale, 30);
  EXPECT_GT(exhale, 30);
}

TEST_F(Live, VolumesBeyondTheMeshModelAreClampedAndCounted) {
  LiveBreathingOptions o = options();
  o.max_volume_ml = 2600;
  LiveBreathing live(o, kOrigin);
  const auto frames = run(live, 0, 10, [](double) { return true; });
  for (const DepictedBreath& f : frames) EXPECT_LE(f.sample.volume_ml, 2600.0);
  EXPECT_GT(live.counts().clamped, 0u);
}

}  // namespace
}  // namespace lungstream::server
