// The registration's internals on Eigen: conversions from the public types,
// the weighted least-squares fit of two point sets (Umeyama 1991) and the
// principal axes of a point set.
#pragma once

#include <Eigen/Dense>

#include "lungstream/sdk/registration.h"

namespace lungstream::sdk::registration {

using Points = Eigen::Matrix3Xd;  // one point per column

Eigen::Vector3d to_eigen(const Point3& p);
Point3 to_point(const Eigen::Vector3d& p);
Eigen::Matrix3d rotation_of(const RigidTransform& t);
// Finite, with an orthonormal rotation of determinant +1 and a positive
// scale: a transform that places the model without distorting it.
bool is_similarity(const RigidTransform& t);
RigidTransform make_transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation,
                              double scale);

struct PointFit {
  RigidTransform transform;
  // Singular values of the weighted cross-covariance, largest first, and
  // whether the unconstrained best orthogonal map was a reflection.
  Eigen::Vector3d singular_values;
  bool reflection = false;
};

// The transform minimising sum_i w_i |s R model_i + t - world_i|^2 with R a
// proper rotation (and s = 1 unless estimate_scale). With unit weights it is
// Eigen::umeyama's; the singular values are what the reflection check needs.
// Expects positive total weight and a non-degenerate model set.
PointFit fit_points(const Points& model, const Points& world, const Eigen::VectorXd& weights,
                    bool estimate_scale);

// Weighted centroid and the eigen decomposition of the weighted covariance:
// eigenvalues (variances, mm^2) in decreasing order, eigenvectors as columns.
struct PrincipalAxes {
  Eigen::Vector3d centroid;
  Eigen::Vector3d variances;
  Eigen::Matrix3d axes;
};
PrincipalAxes principal_axes(const Points& points, const Eigen::VectorXd& weights);

}  // namespace lungstream::sdk::registration
