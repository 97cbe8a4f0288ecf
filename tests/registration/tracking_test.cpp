// The registration over time: a marker's poses move it, interpolated at the
// display time; bad poses are refused and counted.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "lungstream/sdk/registration.h"

namespace lungstream::sdk {
namespace {

RigidTransform about_z(double degrees, Point3 translation) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  RigidTransform t;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      t.rotation[i][j] = r(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  t.translation_mm = translation;
  return t;
}

void expect_point(const Point3& a, const Point3& b) {
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-9);
}

constexpr std::int64_t kMs = 1'000'000;

TEST(Tracking, InterpolatesTranslationLinearlyAndRotationBySlerp) {
  const MarkerPose a{0, about_z(0.0, {0, 0, 0})};
  const MarkerPose b{10 * kMs, about_z(90.0, {100, 0, 0})};
  const RigidTransform mid = interpolate_pose(a, b, 5 * kMs);
  EXPECT_NEAR(mid.rotation_angle_deg(), 45.0, 1e-9);
  expect_point(mid.translation_mm, {50, 0, 0});
  const RigidTransform quarter = interpolate_pose(a, b, 2'500'000);
  EXPECT_NEAR(quarter.rotation_angle_deg(), 22.5, 1e-9);
}

TEST(Tracking, TheRegistrationMovesWithTheMarker) {
  RegistrationTracker tracker;
  ASSERT_TRUE(tracker.add_pose({0, about_z(0.0, {0, 0, 0})}));
  ASSERT_TRUE(tracker.add_pose({10 * kMs, about_z(0.0, {0, 0, 0})}));
  const RigidTransform registration = about_z(30.0, {5, 6, 7});
  ASSERT_TRUE(tracker.set_registration(registration, 5 * kMs));
  // The patient (and marker) turn 90 degrees about the world's z and shift.
  ASSERT_TRUE(tracker.add_pose({20 * kMs, about_z(90.0, {0, 0, 40})}));
  const Point3 p{10, 20, 30};
  const auto at_20 = tracker.model_to_world(20 * kMs);
  ASSERT_TRUE(at_20) << at_20.error().message;
  expect_point(at_20->apply(p), about_z(90.0, {0, 0, 40}).compose(registration).apply(p));
  const auto at_15 = tracker.model_to_world(15 * kMs);
  ASSERT_TRUE(at_15);
  expect_point(at_15->apply(p), about_z(45.0, {0, 0, 20}).compose(registration).apply(p));
  // Held for max_hold_ns past the newest pose, then refused.
  EXPECT_TRUE(tracker.model_to_world(20 * kMs + 100 * kMs));
  const auto stale = tracker.model_to_world(20 * kMs + 101 * kMs);
  ASSERT_FALSE(stale);
  EXPECT_NE(stale.error().message.find("newest marker pose"), std::string::npos);
  EXPECT_FALSE(tracker.model_to_world(-1));
}

TEST(Tracking, KeepsAShortHistory) {
  RegistrationTracker tracker(RegistrationTracker::Options{4, 100 * kMs});
  for (std::int64_t i = 0; i < 10; ++i) ASSERT_TRUE(tracker.add_pose({i * kMs, about_z(0.0, {0, 0, 0})}));
  ASSERT_TRUE(tracker.set_registration({}, 9 * kMs));
  EXPECT_TRUE(tracker.model_to_world(6 * kMs));
  EXPECT_FALSE(tracker.model_to_world(5 * kMs));  // before the four kept
}

TEST(Tracking, RefusesAndCountsBadPoses) {
  RegistrationTracker tracker;
  EXPECT_FALSE(tracker.model_to_world(0));  // no registration
  EXPECT_FALSE(tracker.set_registration({}, 0));  // no pose
  ASSERT_TRUE(tracker.add_pose({10, about_z(0.0, {0, 0, 0})}));
  EXPECT_FALSE(tracker.add_pose({10, about_z(0.0, {0, 0, 0})}));  // not after the newest
  RigidTransform scaled = about_z(0.0, {0, 0, 0});
  scaled.scale = 2.0;
  EXPECT_FALSE(tracker.add_pose({20, scaled}));
  RigidTransform nan = about_z(0.0, {0, 0, 0});
  nan.translation_mm[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(tracker.add_pose({30, nan}));
  RigidTransform sheared = about_z(0.0, {0, 0, 0});
  sheared.rotation[0][1] = 0.5;
  const auto refused = tracker.add_pose({40, sheared});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("not a finite rigid transform"), std::string::npos);
  EXPECT_EQ(tracker.poses_rejected(), 4u);
}

}  // namespace
}  // namespace lungstream::sdk
