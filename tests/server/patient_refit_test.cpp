// PatientRefit: the PV shape refitted from followed breaths, off the frame
// loop. The breaths come from the PV model itself with known constants, so
// the fit has a truth to find.
#include "patient_refit.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace lungstream::server {
namespace {

using namespace std::chrono_literals;

pv::Patient patient_with_weight(double weight) {
  pv::Patient p = pv::find_preset("normal").value();
  p.pv.weights = {weight};
  return p;
}

// Feeds breaths `first` to `end` of the patient's timeline at 100 Hz, saying
// each completed breath as the tracker would.
void breathe(PatientRefit& refit, const pv::Patient& patient, int end, int first = 0) {
  const pv::BreathingTimeline timeline = pv::BreathingTimeline::create(patient).value();
  const double period = patient.pattern.period_s();
  for (int b = first; b < end; ++b) {
    for (int i = 0; i < 100 * period; ++i) {
      const double t = b * period + i / 100.0;
      refit.add(t, timeline.sample(t).volume_ml);
    }
    refit.breath_completed(b * period, (b + 1) * period);
  }
}

std::optional<PatientShape> wait_for_fit(PatientRefit& refit) {
  for (int i = 0; i < 600; ++i) {
    if (std::optional<PatientShape> shape = refit.take()) return shape;
    std::this_thread::sleep_for(50ms);
  }
  return std::nullopt;
}

TEST(PatientRefit, FindsTheWeightOfThePatientItFollows) {
  const pv::Patient configured = patient_with_weight(0.7);
  const pv::Patient breathing = patient_with_weight(0.4);
  PatientRefit refit(configured);
  breathe(refit, breathing, PatientRefit::kBreathsPerFit);
  const std::optional<PatientShape> shape = wait_for_fit(refit);
  ASSERT_TRUE(shape);
  ASSERT_EQ(shape->weights.size(), 1u);
  EXPECT_NEAR(shape->weights[0], 0.4, 0.05);
  EXPECT_LT(shape->rms_ml, 5.0);
  EXPECT_DOUBLE_EQ(shape->from_s, 0.0);
  EXPECT_NEAR(shape->to_s, 4 * breathing.pattern.period_s(), 1e-9);
  EXPECT_EQ(refit.counts().fitted, 1u);
  EXPECT_FALSE(refit.take()) << "a fit is handed out once";
}

TEST(PatientRefit, FitsOnlyEveryFewBreaths) {
  PatientRefit refit(patient_with_weight(0.7));
  breathe(refit, patient_with_weight(0.7), PatientRefit::kBreathsPerFit - 1);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(refit.counts().started, 0u);
  breathe(refit, patient_with_weight(0.7), PatientRefit::kBreathsPerFit,
          PatientRefit::kBreathsPerFit - 1);
  EXPECT_TRUE(wait_for_fit(refit));
  EXPECT_EQ(refit.counts().started, 1u);
}

TEST(PatientRefit, AFlatSignalIsAFailedFitThatKeepsNoShape) {
  PatientRefit refit(patient_with_weight(0.7));
  for (int b = 0; b < PatientRefit::kBreathsPerFit; ++b) {
    for (int i = 0; i < 400; ++i) refit.add(b * 4.0 + i / 100.0, 2400.0);
    refit.breath_completed(b * 4.0, (b + 1) * 4.0);
  }
  for (int i = 0; i < 600 && refit.counts().failed == 0; ++i) std::this_thread::sleep_for(50ms);
  EXPECT_EQ(refit.counts().failed, 1u);
  EXPECT_EQ(refit.counts().fitted, 0u);
  EXPECT_FALSE(refit.take());
}

TEST(PatientRefit, BreathsCutByADropoutAreNotFitted) {
  PatientRefit refit(patient_with_weight(0.7));
  // Breaths said complete, but only their last second has samples.
  for (int b = 0; b < PatientRefit::kBreathsPerFit; ++b) {
    for (int i = 0; i < 25; ++i) refit.add(b * 4.0 + 3.0 + i / 25.0, 2400.0 + i);
    refit.breath_completed(b * 4.0, (b + 1) * 4.0);
  }
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(refit.counts().started, 0u);
}

}  // namespace
}  // namespace lungstream::server
