// Fitting patient constants: known parameters come back, and bad data is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lungstream/pv/pv.h"
#include "paper_preset.h"

namespace lungstream::pv {
namespace {

struct Trace {
  std::vector<double> time_s, volume_ml, pressure_cmh2o;
};

Trace sample(const Patient& patient, double hz, double seconds, double noise_ml, double offset_s) {
  auto timeline = BreathingTimeline::create(patient);
  EXPECT_TRUE(timeline.ok());
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, noise_ml);
  Trace trace;
  for (int k = 0; k <= int(hz * seconds); ++k) {
    const double t = k / hz;
    const BreathingSample s = timeline->sample(t + offset_s);
    trace.time_s.push_back(t);
    trace.volume_ml.push_back(s.volume_ml + (noise_ml > 0 ? noise(rng) : 0.0));
    trace.pressure_cmh2o.push_back(s.pressure_cmh2o);
  }
  return trace;
}

void print_fit(const char* what, const FitResult& fit) {
  const Patient& p = fit.patient;
  std::printf("%s: %s fit, FRC %.1f, TV %.1f, N %d, weights", what,
              fit.mode == FitMode::periodic ? "periodic" : "per-breath", p.pv.frc_ml, p.pv.tidal_ml,
              p.pv.steps);
  for (double w : p.pv.weights) std::printf(" %.3f", w);
  std::printf(", %.2f/min, 1:%.2f, RMS %.2f ml\n", p.pattern.breaths_per_min,
              p.pattern.expiratory_ratio / p.pattern.inspiratory_ratio, fit.rms_ml);
}

TEST(FitVolumeTrace, RecoversKnownParametersFromANoisyTrace) {
  Patient truth;
  truth.pv = paper_pv();
  truth.pv.frc_ml = 2600;
  truth.pv.tidal_ml = 450;
  truth.pv.steps = 150;
  truth.pv.weights = {1.0, 0.15};
  truth.pattern.breaths_per_min = 14;
  truth.pattern.expiratory_ratio = 2.5;
  const Trace trace = sample(truth, 50, 30, 5.0, 1.3);  // starts mid-breath
  auto fit = fit_volume_trace(trace.time_s, trace.volume_ml, paper_pv());
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  const Patient& got = fit->patient;
  EXPECT_NEAR(got.pv.frc_ml, 2600, 3);
  EXPECT_NEAR(got.pv.tidal_ml, 450, 3);
  EXPECT_NEAR(got.pattern.breaths_per_min, 14, 0.05);
  EXPECT_NEAR(got.pattern.expiratory_ratio / got.pattern.inspiratory_ratio, 2.5, 0.05);
  EXPECT_NEAR(got.pv.steps, 150, 10);
  EXPECT_NEAR(got.pv.weights[1], 0.15, 0.03);
  EXPECT_TRUE(fit->has_timing);
  // The residual is the noise, and no more.
  EXPECT_NEAR(fit->rms_ml, 5.0, 0.5);
  EXPECT_NEAR(fit->rms_percent_tv, 100.0 * fit->rms_ml / got.pv.tidal_ml, 1e-9);
  EXPECT_EQ(fit->samples, int(trace.time_s.size()));
  print_fit("paper-model trace", *fit);
}

TEST(FitVolumeTrace, RecoversTheNormalPresetsShapeFromANoisyTrace) {
  Patient truth;
  truth.pv.frc_ml = 2600;
  truth.pv.tidal_ml = 450;
  truth.pv.weights = {0.6};
  truth.pattern.breaths_per_min = 14;
  truth.pattern.expiratory_ratio = 2.5;
  const Trace trace = sample(truth, 50, 30, 5.0, 1.3);
  auto fit = fit_volume_trace(trace.time_s, trace.volume_ml, PvParameters{});
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  const Patient& got = fit->patient;
  EXPECT_EQ(fit->mode, FitMode::periodic);
  EXPECT_NEAR(got.pv.frc_ml, 2600, 3);
  EXPECT_NEAR(got.pv.tidal_ml, 450, 3);
  EXPECT_NEAR(got.pattern.breaths_per_min, 14, 0.05);
  EXPECT_NEAR(got.pattern.expiratory_ratio / got.pattern.inspiratory_ratio, 2.5, 0.05);
  EXPECT_NEAR(got.pv.weights[0], 0.6, 0.05);
  EXPECT_NEAR(fit->rms_ml, 5.0, 0.5);
  print_fit("normal-model trace", *fit);
  // 30 s starting 1.3 s into a breath: the six breaths between the first
  // trough and the last, each 60/14 s.
  ASSERT_EQ(fit->breaths.size(), 6u);
  for (const BreathStatistics& b : fit->breaths) {
    EXPECT_NEAR(b.duration_s, 60.0 / 14, 0.1);
    EXPECT_NEAR(b.tidal_ml, 450, 10);
    EXPECT_NEAR(b.rms_ml, 5.0, 1.0);
  }
}

TEST(FitVolumeTrace, AcceptsExactlyTwoWholeBreaths) {
  // From the start of one inhalation to the end of the second exhalation.
  const Trace trace = sample(Patient{}, 50, 8, 0.0, 0.0);
  auto fit = fit_volume_trace(trace.time_s, trace.volume_ml, PvParameters{});
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_NEAR(fit->patient.pattern.breaths_per_min, 15, 0.1);
  EXPECT_NEAR(fit->patient.pv.frc_ml, 2400, 2);
  EXPECT_NEAR(fit->patient.pv.tidal_ml, 500, 2);
  EXPECT_LT(fit->rms_percent_tv, 0.5);
  ASSERT_EQ(fit->breaths.size(), 2u);
  for (const BreathStatistics& b : fit->breaths) {
    EXPECT_NEAR(b.duration_s, 4.0, 0.05);
    EXPECT_NEAR(b.tidal_ml, 500, 5);
  }
}

// Breaths of the normal preset one after another, each with its own rate,
// I:E and tidal volume: a changing rate, a sigh and a long pause.
struct IrregularBreath {
  double breaths_per_min, expiratory_ratio, tidal_ml;
};
const std::vector<IrregularBreath> kIrregular = {
    {15, 2.0, 500}, {20, 2.0, 450}, {12, 2.0, 520}, {10, 2.0, 1100},
    {16, 2.0, 480}, {9, 3.5, 500},  {18, 2.0, 470},
};

Trace irregular_trace(double hz) {
  Trace trace;
  double start = 0.0;
  for (const IrregularBreath& b : kIrregular) {
    Patient p;
    p.pattern.breaths_per_min = b.breaths_per_min;
    p.pattern.expiratory_ratio = b.expiratory_ratio;
    p.pv.tidal_ml = b.tidal_ml;
    auto timeline = BreathingTimeline::create(p);
    EXPECT_TRUE(timeline.ok());
    const double period = p.pattern.period_s();
    for (double t = std::ceil(start * hz) / hz; t < start + period; t += 1.0 / hz) {
      trace.time_s.push_back(t);
      trace.volume_ml.push_back(timeline->sample(t - start).volume_ml);
    }
    start += period;
  }
  trace.time_s.push_back(start);
  trace.volume_ml.push_back(2400.0);
  return trace;
}

TEST(FitVolumeTrace, FitsAnIrregularTraceBreathByBreath) {
  const Trace trace = irregular_trace(50);
  auto fit = fit_volume_trace(trace.time_s, trace.volume_ml, PvParameters{});
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_EQ(fit->mode, FitMode::per_breath);
  ASSERT_EQ(fit->breaths.size(), kIrregular.size());
  double start = 0.0;
  for (std::size_t k = 0; k < kIrregular.size(); ++k) {
    const BreathStatistics& got = fit->breaths[k];
    const double period = 60.0 / kIrregular[k].breaths_per_min;
    EXPECT_NEAR(got.start_s, start, 0.05) << "breath " << k + 1;
    EXPECT_NEAR(got.duration_s, period, 0.05) << "breath " << k + 1;
    EXPECT_NEAR(got.tidal_ml, kIrregular[k].tidal_ml, 0.03 * kIrregular[k].tidal_ml)
        << "breath " << k + 1;
    EXPECT_LT(got.rms_ml, 0.02 * kIrregular[k].tidal_ml) << "breath " << k + 1;
    start += period;
  }
  // The median breath: 15/min, 500 ml.
  EXPECT_NEAR(fit->patient.pattern.breaths_per_min, 15, 0.5);
  EXPECT_NEAR(fit->patient.pv.tidal_ml, 500, 15);
  EXPECT_NEAR(fit->patient.pv.frc_ml, 2400, 5);
  std::printf("irregular trace: rms %.2f ml (%.2f%% of TV) breath by breath\n", fit->rms_ml,
              fit->rms_percent_tv);
}

// A volume trace of the single-compartment model driven by a half-sine muscle
// pressure: not our model, so the fit reports a real residual.
Trace single_compartment_trace() {
  const double c = 100.0, r = 2.0 / 1000.0, period = 60.0 / 12.0, ti = period / 3.0;
  const double frc = 2400.0, dt = 1e-3;
  Trace trace;
  double v = frc;
  for (int k = 0; k <= int(40.0 / dt); ++k) {
    const double t = k * dt, in_cycle = std::fmod(t, period);
    const double muscle = in_cycle < ti ? 8.0 * std::sin(M_PI * in_cycle / ti) : 0.0;
    v += dt * (muscle - (v - frc) / c) / r;
    if (k % 20 == 0) trace.time_s.push_back(t), trace.volume_ml.push_back(v);
  }
  return trace;
}

TEST(FitVolumeTrace, FitsASingleCompartmentTraceAndReportsItsResidual) {
  const Trace trace = single_compartment_trace();
  auto fit = fit_volume_trace(trace.time_s, trace.volume_ml, PvParameters{});
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  const double lo = *std::min_element(trace.volume_ml.begin() + 500, trace.volume_ml.end());
  const double hi = *std::max_element(trace.volume_ml.begin(), trace.volume_ml.end());
  EXPECT_NEAR(fit->patient.pattern.breaths_per_min, 12.0, 0.1);
  EXPECT_NEAR(fit->patient.pv.frc_ml, lo, 0.1 * (hi - lo));
  EXPECT_NEAR(fit->patient.pv.tidal_ml, hi - lo, 0.15 * (hi - lo));
  EXPECT_GT(fit->rms_ml, 0.1);           // a different model: a real residual...
  EXPECT_LT(fit->rms_percent_tv, 15.0);  // ...but the breath is captured
  std::printf("single-compartment trace: rms %.2f ml = %.2f%% of TV, N=%d, weight %.3f, %s\n",
              fit->rms_ml, fit->rms_percent_tv, fit->patient.pv.steps, fit->patient.pv.weights[0],
              fit->mode == FitMode::periodic ? "periodic" : "per breath");
}

TEST(FitPvSamples, RecoversComplianceAndShapeFromPvSamples) {
  Patient truth;
  truth.pv = paper_pv();
  truth.pv.steps = 150;
  truth.pv.weights = {1.0, 0.15};
  truth.mechanics.compliance_ml_per_cmh2o = 80;
  const Trace trace = sample(truth, 100, 4, 0.0, 0.0);
  auto fit = fit_pv_samples(trace.pressure_cmh2o, trace.volume_ml, paper_pv());
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_NEAR(fit->patient.pv.frc_ml, 2400, 1);
  EXPECT_NEAR(fit->patient.pv.tidal_ml, 500, 1);
  EXPECT_NEAR(fit->patient.mechanics.compliance_ml_per_cmh2o, 80, 1);
  EXPECT_LT(fit->rms_ml, 2.0);
  EXPECT_FALSE(fit->has_timing);
}

TEST(FitRefuses, TooFewSamplesNonIncreasingTimeNanAndFlatTraces) {
  const PvParameters pv;
  EXPECT_FALSE(fit_volume_trace({0, 1, 2}, {1, 2, 3}, pv).ok());
  Trace trace = sample(Patient{}, 20, 20, 0, 0);
  Trace backwards = trace;
  backwards.time_s[10] = backwards.time_s[9];
  auto r = fit_volume_trace(backwards.time_s, backwards.volume_ml, pv);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("must increase"), std::string::npos);
  Trace nan = trace;
  nan.volume_ml[5] = std::nan("");
  EXPECT_FALSE(fit_volume_trace(nan.time_s, nan.volume_ml, pv).ok());
  std::vector<double> flat(trace.time_s.size(), 2400.0);
  EXPECT_FALSE(fit_volume_trace(trace.time_s, flat, pv).ok());
  const Trace one_breath = sample(Patient{}, 20, 3.5, 0, 0);
  r = fit_volume_trace(one_breath.time_s, one_breath.volume_ml, pv);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("need at least two breaths"), std::string::npos);
  EXPECT_FALSE(fit_pv_samples(trace.pressure_cmh2o, flat, pv).ok());
  std::vector<double> rising(trace.time_s.size());
  for (std::size_t i = 0; i < rising.size(); ++i) rising[i] = 2400.0 + double(i);
  EXPECT_FALSE(fit_pv_samples(trace.pressure_cmh2o, rising, pv).ok());  // no deflation limb
}

}  // namespace
}  // namespace lungstream::pv
