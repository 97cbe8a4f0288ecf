// The real-time timeline the server samples every frame.
#include <gtest/gtest.h>

#include <cmath>

#include "lungstream/pv/pv.h"

namespace lungstream::pv {
namespace {

BreathingTimeline make(const Patient& patient = {}) {
  auto timeline = BreathingTimeline::create(patient);
  EXPECT_TRUE(timeline.ok()) << (timeline.ok() ? "" : timeline.error().message);
  return std::move(timeline).value();
}

TEST(BreathingTimeline, StartsAtFrcAndPeaksAtEndInspiration) {
  const BreathingTimeline t = make();
  const double ti = Patient{}.pattern.inspiratory_s();
  EXPECT_DOUBLE_EQ(Patient{}.pattern.period_s(), 4.0);  // 15 breaths a minute
  EXPECT_NEAR(ti, 4.0 / 3.0, 1e-12);                    // I:E 1:2
  EXPECT_NEAR(t.sample(0.0).volume_ml, 2400.0, 1e-9);
  EXPECT_NEAR(t.sample(ti - 1e-9).volume_ml, 2900.0, 1e-3);
  EXPECT_EQ(t.sample(0.5).phase, Phase::inhale);
  EXPECT_EQ(t.sample(2.0).phase, Phase::exhale);
  EXPECT_NEAR(t.sample(ti / 2).phase_fraction, 0.5, 1e-9);
}

TEST(BreathingTimeline, VolumeIsContinuousAcrossPhaseBoundaries) {
  const BreathingTimeline t = make();
  const double ti = Patient{}.pattern.inspiratory_s(), period = 4.0;
  for (double boundary : {ti, period, period + ti, 2 * period}) {
    const double before = t.sample(boundary - 1e-9).volume_ml;
    const double after = t.sample(boundary + 1e-9).volume_ml;
    EXPECT_NEAR(before, after, 1e-3) << "at " << boundary << " s";
  }
  // And everywhere else: each change of volume is what the flow explains
  // (except across a phase boundary, where the flow reverses at once).
  BreathingSample previous = t.sample(0.0);
  for (int k = 1; k <= 12000; ++k) {
    const BreathingSample s = t.sample(k / 1000.0);
    const double explained = 0.5 * (previous.flow_ml_s + s.flow_ml_s) * 1e-3;
    if (s.phase == previous.phase) {
      EXPECT_NEAR(s.volume_ml - previous.volume_ml, explained, 0.05) << "at " << s.time_s << " s";
    }
    previous = s;
  }
}

TEST(BreathingTimeline, RepeatsEveryBreath) {
  const BreathingTimeline t = make();
  for (double time : {0.1, 1.0, 2.5, 3.9}) {
    EXPECT_NEAR(t.sample(time).volume_ml, t.sample(time + 40.0).volume_ml, 1e-6);
    EXPECT_EQ(t.sample(time).phase, t.sample(time + 4.0).phase);
  }
}

TEST(BreathingTimeline, FlowIntegratesToTheTidalVolume) {
  const BreathingTimeline t = make();
  const double ti = Patient{}.pattern.inspiratory_s(), dt = 1e-4;
  double inhaled = 0.0, exhaled = 0.0;
  for (double time = 0.5 * dt; time < 4.0; time += dt) {
    const BreathingSample s = t.sample(time);
    (time < ti ? inhaled : exhaled) += s.flow_ml_s * dt;
    if (time < ti) {
      EXPECT_GE(s.flow_ml_s, 0.0);
    } else {
      EXPECT_LE(s.flow_ml_s, 0.0);
    }
  }
  EXPECT_NEAR(inhaled, 500.0, 5.0);
  EXPECT_NEAR(exhaled, -500.0, 5.0);
}

TEST(BreathingTimeline, PressureIsTheSingleCompartmentEquation) {
  Patient p;
  p.mechanics.peep_cmh2o = 5.0;
  const BreathingTimeline t = make(p);
  EXPECT_NEAR(t.sample(0.0).pressure_cmh2o, 5.0, 1e-9);  // at FRC, no flow
  for (double time : {0.3, 1.0, 2.0, 3.5}) {
    const BreathingSample s = t.sample(time);
    EXPECT_NEAR(s.pressure_cmh2o, (s.volume_ml - 2400.0) / 100.0 + 2.0 * s.flow_ml_s / 1000.0 + 5.0,
                1e-9);
  }
}

TEST(BreathingTimeline, RefusesInvalidPatients) {
  Patient p;
  p.pv.steps = 0;
  EXPECT_FALSE(BreathingTimeline::create(p).ok());
}

TEST(Presets, AreValidAndOrderedAsTheConditionsAre) {
  ASSERT_EQ(presets().size(), 4u);  // and `paper`, the seed's constants
  for (const Preset& preset : presets()) {
    EXPECT_TRUE(validate(preset.patient).ok()) << preset.name;
    EXPECT_TRUE(BreathingTimeline::create(preset.patient).ok()) << preset.name;
  }
  const Patient normal = *find_preset("normal");
  const Patient obstructive = *find_preset("obstructive");
  const Patient restrictive = *find_preset("restrictive");
  EXPECT_GT(obstructive.pv.frc_ml, normal.pv.frc_ml);  // air trapping
  EXPECT_GT(obstructive.mechanics.compliance_ml_per_cmh2o,
            normal.mechanics.compliance_ml_per_cmh2o);
  EXPECT_GT(obstructive.mechanics.resistance_cmh2o_s_per_l,
            normal.mechanics.resistance_cmh2o_s_per_l);
  EXPECT_GT(obstructive.pattern.expiratory_s(), normal.pattern.expiratory_s());  // slow exhalation
  EXPECT_LT(restrictive.pv.frc_ml, normal.pv.frc_ml);
  EXPECT_LT(restrictive.mechanics.compliance_ml_per_cmh2o,
            normal.mechanics.compliance_ml_per_cmh2o);
  EXPECT_LT(restrictive.pv.tidal_ml, normal.pv.tidal_ml);
  EXPECT_GT(restrictive.pattern.breaths_per_min, normal.pattern.breaths_per_min);
}

TEST(Presets, UnknownNameListsTheKnownOnes) {
  auto p = find_preset("asthma");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("normal, obstructive, restrictive, paper"), std::string::npos);
}

}  // namespace
}  // namespace lungstream::pv
