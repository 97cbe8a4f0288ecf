// The behaviours of the PV curves that the paper reports (section 5).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lungstream/pv/pv.h"
#include "paper_preset.h"

namespace lungstream::pv {
namespace {

PvCurves curves_for(const PvParameters& pv) {
  auto curves = generate_curves(pv);
  EXPECT_TRUE(curves.ok()) << (curves.ok() ? "" : curves.error().message);
  return std::move(curves).value();
}

TEST(PvCurves, PaperPresetIsThePapersTwoLevelCase) {
  const PvParameters pv = paper_pv();
  EXPECT_EQ(pv.frc_ml, 2400.0);
  EXPECT_EQ(pv.tidal_ml, 500.0);
  EXPECT_EQ(pv.steps, 199);
  EXPECT_EQ(pv.weights, (std::vector<double>{1.0, 0.1}));
  EXPECT_EQ(pv.levels, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(pv.integrator, Integrator::damped);
}

TEST(PvCurves, PaperPathsStartAndEndExactlyAtFrcAndFrcPlusTidal) {
  const PvCurves c = curves_for(paper_pv());
  ASSERT_EQ(c.steps(), 199);
  EXPECT_EQ(c.inhale.volume_ml.front(), 2400.0);
  EXPECT_EQ(c.inhale.volume_ml.back(), 2900.0);
  EXPECT_EQ(c.exhale.volume_ml.front(), 2900.0);
  EXPECT_EQ(c.exhale.volume_ml.back(), 2400.0);
  EXPECT_EQ(c.exhale_plotted_ml(0), 2400.0);
  EXPECT_EQ(c.exhale_plotted_ml(199), 2900.0);
}

TEST(PvCurves, PaperPathsAreMonotoneAndDoNotCross) {
  const PvCurves c = curves_for(paper_pv());
  EXPECT_TRUE(c.monotone(Phase::inhale));
  EXPECT_TRUE(c.monotone(Phase::exhale));
  EXPECT_EQ(c.crossings(), 0);
  // A real loop, not two copies of one curve: exhalation (as plotted) lies above.
  for (int step = 1; step < c.steps(); ++step)
    EXPECT_GE(c.exhale_plotted_ml(step), c.inhale.volume_ml[std::size_t(step)]) << step;
  EXPECT_GT(c.hysteresis_area(), 1000.0);
}

TEST(PvCurves, EachPhaseMovesExactlyTheTidalVolumeForAnyParameters) {
  for (double tidal : {1.0, 350.0, 500.0, 1234.5})
    for (int steps : {2, 17, 199, 1000})
      for (double l2 : {0.0, 0.05, 0.3}) {
        PvParameters pv = paper_pv();
        pv.tidal_ml = tidal;
        pv.steps = steps;
        pv.weights = {1.0, l2};
        const PvCurves c = curves_for(pv);
        EXPECT_DOUBLE_EQ(c.inhale.volume_ml.back() - c.inhale.volume_ml.front(), tidal);
        EXPECT_DOUBLE_EQ(c.exhale.volume_ml.front() - c.exhale.volume_ml.back(), tidal);
      }
}

TEST(PvCurves, ResponseIsLinearInTheForceSoTheScaledPathIsExact) {
  // The last step, recomputed from eq. 2 with the stored state, lands on FRC+TV.
  const PvCurves c = curves_for(paper_pv());
  const std::size_t n = std::size_t(c.steps());
  const double last = c.inhale.volume_ml[n - 1] + c.inhale.velocity_ml[n - 1] +
                      0.5 * c.inhale.acceleration_ml[n - 1];
  EXPECT_NEAR(last, 2900.0, 1e-9);
  // Doubling TV doubles every increment: the force scales, the shape does not.
  PvParameters doubled = paper_pv();
  doubled.tidal_ml = 1000.0;
  const PvCurves d = curves_for(doubled);
  for (std::size_t i = 0; i <= n; ++i)
    EXPECT_NEAR(d.inhale.volume_ml[i] - 2400.0, 2.0 * (c.inhale.volume_ml[i] - 2400.0), 1e-9);
  EXPECT_NEAR(d.inhale.force_per_mass, 2.0 * c.inhale.force_per_mass, 1e-15);
}

TEST(PvCurves, RaisingL2WidensTheHysteresis) {
  PvParameters low = paper_pv(), high = paper_pv();
  low.weights = {1.0, 0.1};
  high.weights = {1.0, 0.2};
  const double area_low = curves_for(low).hysteresis_area();
  const double area_high = curves_for(high).hysteresis_area();
  EXPECT_GT(area_high, area_low * 1.2);
  EXPECT_EQ(curves_for(high).crossings(), 0);
}

TEST(PvCurves, ChangingNMovesTheEndMoreThanTheStart) {
  PvParameters short_breath = paper_pv(), long_breath = paper_pv();
  short_breath.steps = 189;
  long_breath.steps = 199;
  const PvCurves a = curves_for(short_breath), b = curves_for(long_breath);
  // Compare both at the same iteration, as Fig. 3a overlays them.
  double start_gap = 0.0, end_gap = 0.0;
  for (int step = 0; step <= 20; ++step)
    start_gap = std::max(start_gap, std::abs(a.inhale.volume_ml[std::size_t(step)] -
                                             b.inhale.volume_ml[std::size_t(step)]));
  for (int step = 150; step <= 189; ++step)
    end_gap = std::max(end_gap, std::abs(a.inhale.volume_ml[std::size_t(step)] -
                                         b.inhale.volume_ml[std::size_t(step)]));
  EXPECT_GT(end_gap, 10.0 * start_gap);
  EXPECT_GT(end_gap, 2.0);
}

TEST(PvCurves, DampingFollowsEquationSevenAndIsContinuousOverTheBreath) {
  const PvParameters pv = paper_pv();
  const auto inhale = damping_profile(pv, Phase::inhale);
  const auto exhale = damping_profile(pv, Phase::exhale);
  const double pi = std::acos(-1.0);
  for (int i = 0; i <= pv.steps; ++i) {
    const double expected = 1.0 - std::sin(i * pi / 199.0) - 0.1 * std::sin(i * pi / (2.0 * 199.0));
    EXPECT_NEAR(inhale[std::size_t(i)], expected, 1e-12);
  }
  EXPECT_DOUBLE_EQ(inhale.front(), 1.0);            // D starts at its maximum, M (section 4.1)
  EXPECT_DOUBLE_EQ(exhale.front(), inhale.back());  // no jump at end-inspiration
  EXPECT_DOUBLE_EQ(exhale.back(), inhale.front());  // nor at end-expiration
}

TEST(PvCurves, AnyNumberOfLevels) {
  PvParameters pv = paper_pv();
  pv.weights = {0.8, 0.1, 0.05, 0.02};
  pv.levels = {1.0, 2.0, 3.0, 4.0};
  const PvCurves c = curves_for(pv);
  EXPECT_EQ(c.crossings(), 0);
  EXPECT_TRUE(c.monotone(Phase::inhale));
  const auto d = damping_profile(pv, Phase::inhale);
  const double pi = std::acos(-1.0), x = 50.0 * pi / 199.0;
  EXPECT_NEAR(d[50],
              1 - 0.8 * std::sin(x) - 0.1 * std::sin(x / 2) - 0.05 * std::sin(x / 3) -
                  0.02 * std::sin(x / 4),
              1e-12);
}

// Largest step against the phase's direction, in ml (0 for a monotone path).
double worst_backward_ml(const PvCurves& c) {
  double worst = 0.0;
  for (std::size_t i = 1; i < c.inhale.volume_ml.size(); ++i) {
    worst = std::max(worst, c.inhale.volume_ml[i - 1] - c.inhale.volume_ml[i]);
    worst = std::max(worst, c.exhale.volume_ml[i] - c.exhale.volume_ml[i - 1]);
  }
  return worst;
}

TEST(PvCurves, DampedPathsBarelyStepBackForRandomValidParameters) {
  // Eq. 2's half-acceleration term can overshoot by a hair when the damping
  // changes fast (few steps, steep weights); it stays below 0.1% of TV.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> weight(0.0, 1.5), divisor(1.0, 10.0);
  const int step_choices[] = {2, 3, 5, 10, 50, 199, 1000};
  int tried = 0, monotone = 0;
  double worst = 0.0;
  while (tried < 2000) {
    PvParameters pv = paper_pv();
    pv.steps = step_choices[rng() % 7];
    const std::size_t levels = 1 + rng() % 4;
    pv.weights.clear();
    pv.levels.clear();
    for (std::size_t i = 0; i < levels; ++i) {
      pv.weights.push_back(weight(rng));
      pv.levels.push_back(divisor(rng));
    }
    if (!validate(pv).ok()) continue;  // e.g. damping below -M: refused, not drawn
    ++tried;
    const PvCurves c = curves_for(pv);
    const double back = worst_backward_ml(c);
    monotone += back == 0.0;
    worst = std::max(worst, back);
    EXPECT_LT(back, 1e-3 * pv.tidal_ml)
        << "N=" << pv.steps << " weights " << ::testing::PrintToString(pv.weights) << " levels "
        << ::testing::PrintToString(pv.levels);
  }
  EXPECT_GT(monotone, 1900);
  std::printf("%d of %d random settings monotone; worst backward step %.3g ml of 500\n", monotone,
              tried, worst);
}

}  // namespace
}  // namespace lungstream::pv
