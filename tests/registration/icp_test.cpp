// Surface refinement on the built-in lung: a one-sided, noisy cloud with
// outliers, from a perturbed start, brought back to the truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "lung_cloud.h"

namespace lungstream::sdk {
namespace {

double max_vertex_error_mm(const mesh::Mesh& m, const RigidTransform& a, const RigidTransform& b) {
  double worst = 0.0;
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const Point3 p{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
    const Point3 pa = a.apply(p), pb = b.apply(p);
    worst = std::max(worst, std::hypot(pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]));
  }
  return worst;
}

TEST(Icp, BringsAPerturbedOneSidedNoisyCloudOfTheBuiltinLungToTheTruth) {
  const auto lung = mesh::builtin_lung(100'000);
  ASSERT_TRUE(lung);
  const RigidTransform truth = lung_cloud::truth();
  const std::vector<double> cloud = lung_cloud::anterior_cloud(*lung, truth, 20'000, 0.5, 0.05);
  const RigidTransform start = lung_cloud::perturbed(truth);
  ASSERT_NEAR(start.inverse().compose(truth).rotation_angle_deg(), 10.0, 1e-9);
  const Point3 origin = start.inverse().compose(truth).translation_mm;
  ASSERT_NEAR(std::hypot(origin[0], origin[1], origin[2]), 20.0, 1e-9);

  const auto fit = refine_on_surface({lung->positions, lung->indices}, cloud, start);
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_TRUE(fit->converged);
  EXPECT_LT(fit->model_to_world.inverse().compose(truth).rotation_angle_deg(), 0.5);
  EXPECT_LT(max_vertex_error_mm(*lung, fit->model_to_world, truth), 0.5);
  EXPECT_LT(fit->rms_mm, 1.0);
  EXPECT_GT(fit->inlier_fraction, 0.8);
  EXPECT_LT(fit->inlier_fraction, 0.96);  // the outliers are not counted in
}

TEST(Icp, RefusesBadInput) {
  const SurfaceModel triangle{{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2}};
  const std::vector<double> cloud(18, 0.5);
  EXPECT_NE(refine_on_surface({{0, 0, 0}, {}}, cloud, {}).error().message.find("at least one triangle"),
            std::string::npos);
  EXPECT_NE(refine_on_surface({triangle.positions_mm, {0, 1, 7}}, cloud, {}).error().message.find("past its 3"),
            std::string::npos);
  EXPECT_NE(refine_on_surface(triangle, {1, 2, 3}, {}).error().message.find("at least 6 points"),
            std::string::npos);
  auto nan_cloud = cloud;
  nan_cloud[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(refine_on_surface(triangle, nan_cloud, {}).error().message.find("non-finite"), std::string::npos);
  RigidTransform mirrored;
  mirrored.rotation[0][0] = -1.0;
  EXPECT_NE(refine_on_surface(triangle, cloud, mirrored).error().message.find("proper rotation"),
            std::string::npos);
  // A flat triangle leaves sliding in its plane free: refused, not a guess.
  EXPECT_NE(refine_on_surface(triangle, cloud, {}).error().message.find("six degrees"), std::string::npos);
}

}  // namespace
}  // namespace lungstream::sdk
