// Parameters that make no sense are refused with a message that names them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lungstream/pv/pv.h"
#include "paper_preset.h"

namespace lungstream::pv {
namespace {

std::string refusal(const PvParameters& pv) {
  auto curves = generate_curves(pv);
  EXPECT_FALSE(curves.ok());
  if (curves.ok()) return "";
  EXPECT_EQ(curves.error().code, Error::Code::invalid_argument);
  EXPECT_EQ(curves.error().message.find('\n'), std::string::npos) << "one line";
  return curves.error().message;
}

TEST(PvValidation, RefusesTooFewSteps) {
  PvParameters pv = paper_pv();
  pv.steps = 1;
  EXPECT_NE(refusal(pv).find("steps N"), std::string::npos);
  pv.steps = -5;
  EXPECT_NE(refusal(pv).find("steps N"), std::string::npos);
}

TEST(PvValidation, RefusesNonPositiveOrNanTidalVolume) {
  for (double tidal : {0.0, -500.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    PvParameters pv = paper_pv();
    pv.tidal_ml = tidal;
    EXPECT_NE(refusal(pv).find("tidal volume"), std::string::npos) << tidal;
  }
}

TEST(PvValidation, RefusesNanFrcAndWeights) {
  PvParameters pv = paper_pv();
  pv.frc_ml = std::nan("");
  EXPECT_NE(refusal(pv).find("FRC"), std::string::npos);
  pv = paper_pv();
  pv.weights = {1.0, std::nan("")};
  EXPECT_NE(refusal(pv).find("weight of level 2"), std::string::npos);
}

TEST(PvValidation, RefusesWeightsThatMakeTheDampingMeaningless) {
  PvParameters pv = paper_pv();
  pv.weights = {2.5, 0.5};  // D/M would fall to about -2
  EXPECT_NE(refusal(pv).find("damping D/M reach"), std::string::npos);
  pv.weights = {-0.5, 0.1};  // D above its maximum M
  EXPECT_NE(refusal(pv).find(">= 0"), std::string::npos);
  pv = paper_pv();
  pv.weights = {1.0, 0.1, 0.2};  // three weights, two divisors
  EXPECT_NE(refusal(pv).find("level divisors"), std::string::npos);
  pv = paper_pv();
  pv.levels = {1.0, 0.5};  // the sine would pass pi
  EXPECT_NE(refusal(pv).find("divisor of level 2"), std::string::npos);
  pv = paper_pv();
  pv.weights = {};
  pv.levels = {};
  EXPECT_NE(refusal(pv).find("damping weights"), std::string::npos);
}

TEST(PvValidation, RefusesBadTimingAndMechanics) {
  Patient p;
  p.pattern.breaths_per_min = 0;
  EXPECT_FALSE(validate(p).ok());
  p = {};
  p.pattern.inspiratory_ratio = -1;
  EXPECT_FALSE(validate(p).ok());
  p = {};
  p.mechanics.compliance_ml_per_cmh2o = 0;
  EXPECT_FALSE(validate(p).ok());
  p = {};
  p.mechanics.resistance_cmh2o_s_per_l = std::nan("");
  EXPECT_FALSE(validate(p).ok());
  EXPECT_TRUE(validate(Patient{}).ok());
}

}  // namespace
}  // namespace lungstream::pv
