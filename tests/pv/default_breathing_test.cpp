// The default patient breathes like a person at rest (shared/PHYSIOLOGY.md):
// an inhalation spread over Ti that peaks at 0.4-0.8 L/s, and a passive
// exhalation that is an exponential with tau = R C. The flow is dV/dt of the
// sampled volume, as a spirometer would see it, not the timeline's own flow.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {
namespace {

constexpr double kHz = 1000.0;

// One breath sampled at kHz, with dV/dt by central differences in L/s.
struct SampledBreath {
  std::vector<double> time_s, volume_ml, flow_l_s;
  std::vector<Phase> phase;
};

SampledBreath sample_breath(const Patient& patient) {
  auto timeline = BreathingTimeline::create(patient);
  EXPECT_TRUE(timeline.ok()) << (timeline.ok() ? "" : timeline.error().message);
  SampledBreath b;
  const int samples = int(patient.pattern.period_s() * kHz);
  for (int k = 0; k <= samples; ++k) {
    const BreathingSample s = timeline->sample(k / kHz);
    b.time_s.push_back(s.time_s);
    b.volume_ml.push_back(s.volume_ml);
    b.phase.push_back(s.phase);
  }
  b.flow_l_s.assign(b.time_s.size(), 0.0);
  for (std::size_t i = 1; i + 1 < b.time_s.size(); ++i)
    b.flow_l_s[i] = (b.volume_ml[i + 1] - b.volume_ml[i - 1]) * kHz / 2.0 / 1000.0;
  return b;
}

double peak_inspiratory_flow(const SampledBreath& b) {
  double peak = 0.0;
  for (std::size_t i = 0; i < b.time_s.size(); ++i)
    if (b.phase[i] == Phase::inhale) peak = std::max(peak, b.flow_l_s[i]);
  return peak;
}

// Least squares of log(V - FRC) against time over the exhalation, from 95%
// down to 5% of the tidal volume above FRC.
struct ExponentialFit {
  double tau_s = 0.0, r_squared = 0.0;
};
ExponentialFit fit_exhalation(const SampledBreath& b, const Patient& patient) {
  std::vector<double> t, y;
  for (std::size_t i = 0; i < b.time_s.size(); ++i) {
    const double above = b.volume_ml[i] - patient.pv.frc_ml;
    if (b.phase[i] != Phase::exhale || above > 0.95 * patient.pv.tidal_ml ||
        above < 0.05 * patient.pv.tidal_ml)
      continue;
    t.push_back(b.time_s[i]);
    y.push_back(std::log(above));
  }
  EXPECT_GT(t.size(), 100u);
  const double n = double(t.size());
  double mt = 0, my = 0;
  for (std::size_t i = 0; i < t.size(); ++i) mt += t[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    sxy += (t[i] - mt) * (y[i] - my);
    sxx += (t[i] - mt) * (t[i] - mt);
    syy += (y[i] - my) * (y[i] - my);
  }
  return {-sxx / sxy, sxy * sxy / (sxx * syy)};
}

double tau_rc_s(const Patient& p) {
  return p.mechanics.resistance_cmh2o_s_per_l * p.mechanics.compliance_ml_per_cmh2o / 1000.0;
}

TEST(DefaultBreathing, IsTheNormalPresetAtRest) {
  const Patient p;
  EXPECT_EQ(p.pv.tidal_ml, 500.0);
  EXPECT_EQ(p.pattern.breaths_per_min, 15.0);
  EXPECT_EQ(p.pattern.expiratory_ratio / p.pattern.inspiratory_ratio, 2.0);
  EXPECT_EQ(p.pv.exhalation, Exhalation::passive);
  EXPECT_EQ(find_preset("normal")->pv.weights, p.pv.weights);
  EXPECT_NEAR(tau_rc_s(p), 0.2, 1e-12);
}

TEST(DefaultBreathing, PeakInspiratoryFlowIsThatOfQuietBreathing) {
  const SampledBreath b = sample_breath(Patient{});
  const double peak = peak_inspiratory_flow(b);
  std::printf("default patient: peak inspiratory flow %.3f L/s\n", peak);
  EXPECT_GE(peak, 0.4);
  EXPECT_LE(peak, 0.8);
}

TEST(DefaultBreathing, InhalationIsSpreadOverTheWholeInspiratoryTime) {
  const Patient p;
  const SampledBreath b = sample_breath(p);
  const double ti = p.pattern.inspiratory_s(), peak = peak_inspiratory_flow(b);
  int above_half = 0, inhaling = 0;
  double middle_third_ml = 0.0;
  for (std::size_t i = 1; i + 1 < b.time_s.size(); ++i) {
    if (b.phase[i] != Phase::inhale) continue;
    ++inhaling;
    above_half += b.flow_l_s[i] > 0.5 * peak;
    if (b.time_s[i] > ti / 3 && b.time_s[i] <= 2 * ti / 3)
      middle_third_ml += b.volume_ml[i] - b.volume_ml[i - 1];
  }
  const double share_above_half = double(above_half) / inhaling;
  std::printf(
      "default patient: flow above half its peak for %.0f%% of Ti; the middle third of "
      "Ti moves %.0f%% of TV\n",
      100 * share_above_half, 100 * middle_third_ml / p.pv.tidal_ml);
  // A sine moves the same volume above half its peak for 67% of Ti, with 50%
  // of it in the middle third; the paper's constants give 16% and 76%.
  EXPECT_GE(share_above_half, 0.5);
  EXPECT_LE(middle_third_ml, 0.6 * p.pv.tidal_ml);
  EXPECT_GE(middle_third_ml, 0.34 * p.pv.tidal_ml);  // and still a bell, not a plateau
}

TEST(DefaultBreathing, ExhalationIsAnExponentialWithTauRC) {
  const Patient p;
  const ExponentialFit fit = fit_exhalation(sample_breath(p), p);
  std::printf("default patient: exhalation tau %.4f s (R C = %.3f s), R^2 %.6f\n", fit.tau_s,
              tau_rc_s(p), fit.r_squared);
  EXPECT_GE(fit.r_squared, 0.999);
  EXPECT_NEAR(fit.tau_s, tau_rc_s(p), 0.05 * tau_rc_s(p));
}

TEST(DefaultBreathing, ExhalationTimeConstantFollowsRAndC) {
  // Wherever the exhalation lasts several tau, its tau is R C.
  for (const auto& [resistance, compliance] :
       {std::pair{1.0, 100.0}, {4.0, 100.0}, {2.0, 50.0}, {3.0, 150.0}}) {
    Patient p;
    p.mechanics.resistance_cmh2o_s_per_l = resistance;
    p.mechanics.compliance_ml_per_cmh2o = compliance;
    const ExponentialFit fit = fit_exhalation(sample_breath(p), p);
    EXPECT_GE(fit.r_squared, 0.999) << "R " << resistance << " C " << compliance;
    EXPECT_NEAR(fit.tau_s, tau_rc_s(p), 0.05 * tau_rc_s(p))
        << "R " << resistance << " C " << compliance;
  }
}

TEST(DefaultBreathing, PassiveExhalationNeedsNoMusclePressure) {
  // The pressure of the equation of motion, (V - FRC)/C + R dV/dt, is what
  // the muscles supply; a passive exhalation is the recoil alone.
  auto timeline = BreathingTimeline::create(Patient{});
  ASSERT_TRUE(timeline.ok());
  double inhale_peak = 0.0, exhale_worst = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const BreathingSample s = timeline->sample(k / 1000.0);
    if (s.phase == Phase::inhale)
      inhale_peak = std::max(inhale_peak, s.pressure_cmh2o);
    else
      exhale_worst = std::max(exhale_worst, std::abs(s.pressure_cmh2o));
  }
  EXPECT_GT(inhale_peak, 3.0);
  EXPECT_LT(exhale_worst, 0.05 * inhale_peak);
}

TEST(DefaultBreathing, EveryPresetExhalesOntoItsFrc) {
  // Obstruction (tau = 1.2 s in a 2.8 s exhalation) leaves the exhalation
  // unfinished: it still ends on FRC, the volume at the end of expiration.
  for (const Preset& preset : presets()) {
    auto timeline = BreathingTimeline::create(preset.patient);
    ASSERT_TRUE(timeline.ok()) << preset.name;
    const double period = preset.patient.pattern.period_s();
    EXPECT_NEAR(timeline->sample(period - 1e-9).volume_ml, preset.patient.pv.frc_ml, 1e-3)
        << preset.name;
    EXPECT_TRUE(timeline->curves().monotone(Phase::exhale)) << preset.name;
    EXPECT_TRUE(timeline->curves().monotone(Phase::inhale)) << preset.name;
  }
}

TEST(DefaultBreathing, PaperPresetKeepsThePapersConcentratedInhalation) {
  const Patient paper = *find_preset("paper");
  EXPECT_EQ(paper.pv.weights, (std::vector<double>{1.0, 0.1}));
  EXPECT_EQ(paper.pv.levels, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(paper.pv.steps, 199);
  EXPECT_EQ(paper.pv.exhalation, Exhalation::driven);
  const double peak = peak_inspiratory_flow(sample_breath(paper));
  std::printf("paper preset: peak inspiratory flow %.3f L/s\n", peak);
  EXPECT_GT(peak, 2.0);
}

}  // namespace
}  // namespace lungstream::pv
