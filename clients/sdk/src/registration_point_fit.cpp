// The weighted least-squares similarity of two point sets (Umeyama 1991,
// "Least-squares estimation of transformation parameters between two point
// patterns", IEEE TPAMI 13(4)), and the principal axes of a point set.
#include "registration_math.h"

namespace lungstream::sdk::registration {

PointFit fit_points(const Points& model, const Points& world, const Eigen::VectorXd& weights,
                    bool estimate_scale) {
  const double total = weights.sum();
  const Eigen::Vector3d model_mean = model * weights / total;
  const Eigen::Vector3d world_mean = world * weights / total;
  const Points model_centered = model.colwise() - model_mean;
  const Points world_centered = world.colwise() - world_mean;
  const Eigen::Matrix3d covariance =
      world_centered * weights.asDiagonal() * model_centered.transpose() / total;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d signs = Eigen::Vector3d::Ones();
  const bool reflection = svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0;
  if (reflection) signs(2) = -1.0;  // the nearest proper rotation
  const Eigen::Matrix3d rotation = svd.matrixU() * signs.asDiagonal() * svd.matrixV().transpose();

  double scale = 1.0;
  if (estimate_scale) {
    const double model_variance =
        (model_centered.colwise().squaredNorm().transpose().cwiseProduct(weights)).sum() / total;
    scale = svd.singularValues().dot(signs) / model_variance;
  }
  const Eigen::Vector3d translation = world_mean - scale * rotation * model_mean;
  return {make_transform(rotation, translation, scale), svd.singularValues(), reflection};
}

PrincipalAxes principal_axes(const Points& points, const Eigen::VectorXd& weights) {
  const double total = weights.sum();
  const Eigen::Vector3d centroid = points * weights / total;
  const Points centered = points.colwise() - centroid;
  const Eigen::Matrix3d covariance = centered * weights.asDiagonal() * centered.transpose() / total;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  // Eigen sorts increasing; the contract is decreasing.
  return {centroid, eigen.eigenvalues().reverse(), eigen.eigenvectors().rowwise().reverse()};
}

}  // namespace lungstream::sdk::registration
