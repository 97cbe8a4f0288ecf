// Paired-point registration: exact recovery, the error formulas against a
// Monte Carlo of isotropic Gaussian localization error, outliers, and every
// input it must refuse.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "lungstream/sdk/registration.h"

namespace lungstream::sdk {
namespace {

std::vector<Fiducial> model_fiducials() {
  // Spread over a chest as skin markers would be (mm, LPS).
  return {{"sternal_notch", {0, -110, 60}},  {"xiphoid", {5, -120, -120}},
          {"left_clavicle", {120, -80, 70}}, {"right_clavicle", {-115, -85, 65}},
          {"left_rib", {150, -20, -90}},     {"right_rib", {-145, -30, -100}},
          {"spine", {0, 110, -20}}};
}

Eigen::Index at(std::size_t i) { return static_cast<Eigen::Index>(i); }

RigidTransform known_transform(double scale) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  RigidTransform t;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) t.rotation[i][j] = r(at(i), at(j));
  t.translation_mm = {412.5, -73.25, 1250.0};
  t.scale = scale;
  return t;
}

std::vector<Fiducial> transformed(const std::vector<Fiducial>& model, const RigidTransform& t) {
  std::vector<Fiducial> out;
  for (const Fiducial& f : model) out.push_back({f.name, t.apply(f.position_mm)});
  return out;
}

// The model fiducials through known_transform(1), each coordinate with
// Gaussian noise of `sigma_mm`.
std::vector<Fiducial> noisy_world(std::uint64_t seed, double sigma_mm) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_mm);
  auto world = transformed(model_fiducials(), known_transform(1.0));
  for (Fiducial& f : world)
    for (double& c : f.position_mm) c += noise(rng);
  return world;
}

void expect_same(const RigidTransform& a, const RigidTransform& b, double tolerance) {
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) EXPECT_NEAR(a.rotation[i][j], b.rotation[i][j], tolerance);
    EXPECT_NEAR(a.translation_mm[i], b.translation_mm[i], tolerance * 1000.0);
  }
  EXPECT_NEAR(a.scale, b.scale, tolerance);
}

TEST(Fiducials, RecoversAKnownRigidTransformFromNoiseFreePairs) {
  const RigidTransform truth = known_transform(1.0);
  const auto fit = register_fiducials(model_fiducials(), transformed(model_fiducials(), truth));
  ASSERT_TRUE(fit) << fit.error().message;
  expect_same(fit->model_to_world, truth, 1e-9);
  EXPECT_LT(fit->fre_mm, 1e-9);
  EXPECT_EQ(fit->fiducials_used(), 7u);
  EXPECT_TRUE(fit->outliers().empty());
}

TEST(Fiducials, RecoversScaleOnlyWhenAsked) {
  const RigidTransform truth = known_transform(1.25);
  const auto world = transformed(model_fiducials(), truth);
  PairedPointOptions options;
  options.estimate_scale = true;
  const auto scaled = register_fiducials(model_fiducials(), world, options);
  ASSERT_TRUE(scaled) << scaled.error().message;
  expect_same(scaled->model_to_world, truth, 1e-9);
  const auto rigid = register_fiducials(model_fiducials(), world);
  ASSERT_TRUE(rigid);
  EXPECT_EQ(rigid->model_to_world.scale, 1.0);
  EXPECT_GT(rigid->fre_mm, 10.0);  // a rigid fit cannot absorb 25% of scale
}

TEST(Fiducials, UnitWeightsGiveEigenUmeyamasTransform) {
  const auto model = model_fiducials();
  const auto world = noisy_world(7, 2.0);
  Eigen::Matrix3Xd src(3, model.size()), dst(3, model.size());
  for (std::size_t i = 0; i < model.size(); ++i)
    for (std::size_t a = 0; a < 3; ++a) {
      src(at(a), at(i)) = model[i].position_mm[a];
      dst(at(a), at(i)) = world[i].position_mm[a];
    }
  const Eigen::Matrix4d eigen = Eigen::umeyama(src, dst, false);
  const auto fit = register_fiducials(model, world);
  ASSERT_TRUE(fit);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j)
      EXPECT_NEAR(fit->model_to_world.rotation[i][j], eigen(at(i), at(j)), 1e-12);
    EXPECT_NEAR(fit->model_to_world.translation_mm[i], eigen(at(i), 3), 1e-9);
  }
}

TEST(Fiducials, WeightsFavourTheTrustedFiducials) {
  const RigidTransform truth = known_transform(1.0);
  auto world = transformed(model_fiducials(), truth);
  world[6].position_mm[0] += 20.0;  // the spine marker is off
  PairedPointOptions options;
  options.weights = {1, 1, 1, 1, 1, 1, 0};
  const auto fit = register_fiducials(model_fiducials(), world, options);
  ASSERT_TRUE(fit) << fit.error().message;
  expect_same(fit->model_to_world, truth, 1e-9);
  EXPECT_EQ(fit->fiducials_used(), 6u);
}

// Mean FRE^2 and TRE^2 over trials with isotropic Gaussian FLE (sigma per
// axis, so <FLE^2> = 3 sigma^2) against Fitzpatrick, West and Maurer.
TEST(Fiducials, MonteCarloAgreesWithTheFreAndTreFormulas) {
  const auto model = model_fiducials();
  const RigidTransform truth = known_transform(1.0);
  const auto exact = transformed(model, truth);
  const double sigma = 1.0;
  const std::vector<Point3> targets = {{0, 0, 0}, {60, 20, -40}, {-200, 150, 250}};
  std::mt19937_64 rng(20260101);
  std::normal_distribution<double> noise(0.0, sigma);
  const int trials = 2000;
  double fre2 = 0.0;
  std::vector<double> tre2(targets.size(), 0.0);
  FiducialRegistration last;
  PairedPointOptions options;
  options.fle_rms_mm = std::sqrt(3.0) * sigma;
  for (int trial = 0; trial < trials; ++trial) {
    auto world = exact;
    for (Fiducial& f : world)
      for (double& c : f.position_mm) c += noise(rng);
    auto fit = register_fiducials(model, world, options);
    ASSERT_TRUE(fit) << fit.error().message;
    fre2 += fit->fre_mm * fit->fre_mm;
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const Point3 got = fit->model_to_world.apply(targets[t]);
      const Point3 want = truth.apply(targets[t]);
      for (std::size_t a = 0; a < 3; ++a) tre2[t] += (got[a] - want[a]) * (got[a] - want[a]);
    }
    last = std::move(fit.value());
  }
  const double n = static_cast<double>(model.size());
  const double fle2 = 3.0 * sigma * sigma;
  EXPECT_NEAR(fre2 / trials, (1.0 - 2.0 / n) * fle2, 0.10 * (1.0 - 2.0 / n) * fle2);
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const double predicted = std::pow(last.predicted_tre_mm(targets[t]), 2);
    EXPECT_NEAR(tre2[t] / trials, predicted, 0.10 * predicted) << "target " << t;
  }
}

TEST(Fiducials, EstimatesFleFromFre) {
  const auto model = model_fiducials();
  auto world = transformed(model, known_transform(1.0));
  world[0].position_mm[1] += 1.0;
  const auto fit = register_fiducials(model, world);
  ASSERT_TRUE(fit);
  EXPECT_TRUE(fit->fle_estimated);
  EXPECT_NEAR(fit->fle_rms_mm, fit->fre_mm / std::sqrt(1.0 - 2.0 / 7.0), 1e-12);
}

TEST(Fiducials, LeaveOneOutFlagsABumpedFiducial) {
  const auto model = model_fiducials();
  auto world = noisy_world(3, 0.3);
  world[2].position_mm[2] += 15.0;  // left_clavicle bumped
  const auto fit = register_fiducials(model, world);
  ASSERT_TRUE(fit);
  EXPECT_EQ(fit->outliers(), std::vector<std::string>{"left_clavicle"});
  for (const FiducialResidual& r : fit->residuals) EXPECT_GE(r.leave_one_out_mm, 0.0);
}

TEST(Fiducials, NoLeaveOneOutUnderFiveFiducials) {
  auto model = model_fiducials();
  model.resize(4);
  auto world = transformed(model, known_transform(1.0));
  world[1].position_mm[0] += 30.0;
  const auto fit = register_fiducials(model, world);
  ASSERT_TRUE(fit);
  EXPECT_TRUE(fit->outliers().empty());
  for (const FiducialResidual& r : fit->residuals) EXPECT_EQ(r.leave_one_out_mm, -1.0);
}

void expect_refused(const std::vector<Fiducial>& model, const std::vector<Fiducial>& world,
                    const std::string& words, const PairedPointOptions& options = {}) {
  const auto fit = register_fiducials(model, world, options);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(fit.error().message.find(words), std::string::npos) << fit.error().message;
  EXPECT_EQ(fit.error().message.find('\n'), std::string::npos);
}

TEST(FiducialsRefused, FewerThanThreePairs) {
  auto model = model_fiducials();
  auto world = transformed(model, known_transform(1.0));
  world.resize(2);
  expect_refused(model, world, "at least 3 are needed");
}

TEST(FiducialsRefused, CollinearOrCoincidentFiducials) {
  const std::vector<Fiducial> line = {{"a", {0, 0, 0}}, {"b", {10, 10, 10}}, {"c", {20, 20, 20}},
                                      {"d", {-5, -5, -5}}};
  expect_refused(line, line, "collinear");
  const std::vector<Fiducial> point = {{"a", {1, 2, 3}}, {"b", {1, 2, 3}}, {"c", {1, 2, 3}}};
  expect_refused(point, point, "coincide");
  auto world = transformed(model_fiducials(), known_transform(1.0));
  for (Fiducial& f : world) f.position_mm = {5, 5, 5};
  expect_refused(model_fiducials(), world, "measured fiducials coincide");
}

TEST(FiducialsRefused, NamesThatDoNotMatch) {
  auto world = transformed(model_fiducials(), known_transform(1.0));
  world[3].name = "navel";
  expect_refused(model_fiducials(), world, "'navel' is not among the model's");
  auto twice = transformed(model_fiducials(), known_transform(1.0));
  twice[1].name = twice[0].name;
  expect_refused(model_fiducials(), twice, "measured fiducial 'sternal_notch' is given twice");
}

TEST(FiducialsRefused, NonFiniteNumbers) {
  auto world = transformed(model_fiducials(), known_transform(1.0));
  world[4].position_mm[1] = std::numeric_limits<double>::quiet_NaN();
  expect_refused(model_fiducials(), world, "'left_rib' has a non-finite coordinate");
  auto model = model_fiducials();
  model[0].position_mm[2] = std::numeric_limits<double>::infinity();
  expect_refused(model, transformed(model_fiducials(), known_transform(1.0)), "model fiducial");
  PairedPointOptions options;
  options.weights = {1, 1, 1, 1, 1, 1, std::numeric_limits<double>::quiet_NaN()};
  expect_refused(model_fiducials(), transformed(model_fiducials(), known_transform(1.0)),
                 "weights must be finite", options);
  PairedPointOptions fle;
  fle.fle_rms_mm = -1.0;
  expect_refused(model_fiducials(), model_fiducials(), "fle_rms_mm", fle);
}

TEST(FiducialsRefused, AReflection) {
  auto world = transformed(model_fiducials(), known_transform(1.0));
  for (Fiducial& f : world) f.position_mm[0] = -f.position_mm[0];  // mirrored
  expect_refused(model_fiducials(), world, "mirror image");
}

}  // namespace
}  // namespace lungstream::sdk
