// RigidTransform and its conversions to Eigen.
#include <algorithm>
#include <cmath>

#include "registration_math.h"

namespace lungstream::sdk {

using registration::make_transform;
using registration::rotation_of;
using registration::to_eigen;
using registration::to_point;

Point3 RigidTransform::apply(const Point3& model_mm) const {
  return to_point(scale * (rotation_of(*this) * to_eigen(model_mm)) + to_eigen(translation_mm));
}

RigidTransform RigidTransform::compose(const RigidTransform& first) const {
  const Eigen::Matrix3d r = rotation_of(*this);
  return make_transform(r * rotation_of(first),
                        scale * (r * to_eigen(first.translation_mm)) + to_eigen(translation_mm),
                        scale * first.scale);
}

RigidTransform RigidTransform::inverse() const {
  const Eigen::Matrix3d rt = rotation_of(*this).transpose();
  return make_transform(rt, -(rt * to_eigen(translation_mm)) / scale, 1.0 / scale);
}

double RigidTransform::rotation_angle_deg() const {
  const double cosine = (rotation_of(*this).trace() - 1.0) / 2.0;
  return std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI;
}

namespace registration {

Eigen::Vector3d to_eigen(const Point3& p) { return {p[0], p[1], p[2]}; }
Point3 to_point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

Eigen::Matrix3d rotation_of(const RigidTransform& t) {
  Eigen::Matrix3d r;
  for (std::size_t row = 0; row < 3; ++row)
    for (std::size_t col = 0; col < 3; ++col)
      r(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(col)) = t.rotation[row][col];
  return r;
}

bool is_similarity(const RigidTransform& t) {
  const Eigen::Matrix3d r = rotation_of(t);
  return r.allFinite() && to_eigen(t.translation_mm).allFinite() && std::isfinite(t.scale) && t.scale > 0.0 &&
         (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 && r.determinant() > 0.0;
}

RigidTransform make_transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation,
                              double scale) {
  RigidTransform t;
  for (std::size_t row = 0; row < 3; ++row)
    for (std::size_t col = 0; col < 3; ++col)
      t.rotation[row][col] = rotation(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(col));
  t.translation_mm = to_point(translation);
  t.scale = scale;
  return t;
}

}  // namespace registration
}  // namespace lungstream::sdk
