// Why the default reading of eq. 4 is not the literal one (docs/pv-model.md).
#include <gtest/gtest.h>

#include <algorithm>

#include "lungstream/pv/pv.h"
#include "paper_preset.h"

namespace lungstream::pv {
namespace {

PvParameters literal(std::vector<double> weights, std::vector<double> levels) {
  PvParameters pv = paper_pv();
  pv.integrator = Integrator::literal;
  pv.weights = std::move(weights);
  pv.levels = std::move(levels);
  return pv;
}

// The largest backward step of the inhalation in its first half, in ml.
double early_backward_ml(const PvCurves& c) {
  double worst = 0.0;
  for (int i = 1; i <= c.steps() / 2; ++i)
    worst = std::max(worst,
                     c.inhale.volume_ml[std::size_t(i - 1)] - c.inhale.volume_ml[std::size_t(i)]);
  return worst;
}

TEST(LiteralReading, OscillatesAndRunsBackwardsWithThePapersDefaults) {
  auto c = generate_curves(literal({1.0, 0.1}, {1.0, 2.0}));
  ASSERT_TRUE(c.ok()) << c.error().message;
  // Carrying M A[I-1] makes A integrate itself: the volume swings back by
  // tens of ml late in the phase and the two paths cross again and again.
  EXPECT_FALSE(c->monotone(Phase::inhale));
  double worst = 0.0;
  for (std::size_t i = 1; i < c->inhale.volume_ml.size(); ++i)
    worst = std::max(worst, c->inhale.volume_ml[i - 1] - c->inhale.volume_ml[i]);
  EXPECT_GT(worst, 10.0);
  EXPECT_GT(c->crossings(), 5);
  // The unit-force gain explodes (~1e7) where the damped reading's stays ~1e4.
  auto damped = generate_curves(paper_pv());
  EXPECT_GT(damped->inhale.force_per_mass / c->inhale.force_per_mass, 100.0);
}

TEST(LiteralReading, DampedReadingIsMonotoneForEverySettingOfThePapersFigures) {
  for (auto [weights, levels] :
       std::vector<std::pair<std::vector<double>, std::vector<double>>>{{{1, .05}, {1, 2}},
                                                                        {{1, .1}, {1, 2}},
                                                                        {{1, .2}, {1, 2}},
                                                                        {{1, .1}, {1, 1}},
                                                                        {{1, .1}, {1, 3}},
                                                                        {{1, .1}, {1, 4}}}) {
    PvParameters pv = paper_pv();
    pv.weights = weights;
    pv.levels = levels;
    auto c = generate_curves(pv);
    ASSERT_TRUE(c.ok());
    EXPECT_TRUE(c->monotone(Phase::inhale) && c->monotone(Phase::exhale));
    EXPECT_EQ(c->crossings(), 0);
  }
}

TEST(LiteralReading, EarlyInstabilityGrowsAsThePaperDescribes) {
  // Fig. 2a: lower L2 gives instabilities in the initial stages.
  auto l2_05 = generate_curves(literal({1, .05}, {1, 2}));
  auto l2_10 = generate_curves(literal({1, .1}, {1, 2}));
  auto l2_20 = generate_curves(literal({1, .2}, {1, 2}));
  ASSERT_TRUE(l2_05.ok() && l2_10.ok() && l2_20.ok());
  EXPECT_GT(early_backward_ml(*l2_05), 10.0 * early_backward_ml(*l2_10));
  EXPECT_GT(early_backward_ml(*l2_10), 10.0 * early_backward_ml(*l2_20));
  // Fig. 2b: higher second divisors i = 3, 4 do the same.
  auto i3 = generate_curves(literal({1, .1}, {1, 3}));
  auto i4 = generate_curves(literal({1, .1}, {1, 4}));
  ASSERT_TRUE(i3.ok() && i4.ok());
  EXPECT_GT(early_backward_ml(*i3), 10.0 * early_backward_ml(*l2_10));
  EXPECT_GT(early_backward_ml(*i4), early_backward_ml(*i3));
  // The damped reading has none at all.
  EXPECT_EQ(early_backward_ml(*generate_curves(paper_pv())), 0.0);
}

}  // namespace
}  // namespace lungstream::pv
