// Surface refinement: point-to-plane ICP of a measured cloud to the model,
// trimmed to the closest correspondences (a partial view) and weighted with
// Tukey's biweight (noise and outliers), from an initial registration.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "registration_math.h"
#include "registration_surface_index.h"

namespace lungstream::sdk {
namespace {

using registration::SurfaceIndex;

constexpr std::size_t kMinCloudPoints = 6;
// Below this ratio of the smallest to the largest eigenvalue of the step's
// normal equations, some motion leaves the cloud on the surface (a plane
// slides, a sphere turns): the step is undetermined.
constexpr double kMinConditioning = 1e-9;

Error refuse(std::string message) { return {ErrorCode::invalid_argument, std::move(message)}; }

std::optional<Error> check_inputs(const SurfaceModel& model, const std::vector<double>& cloud,
                                  const RigidTransform& initial, const IcpOptions& o) {
  const std::size_t vertices = model.positions_mm.size() / 3;
  if (model.positions_mm.size() % 3 != 0 || model.indices.empty() || model.indices.size() % 3 != 0)
    return refuse("the model needs 3 coordinates per vertex and at least one triangle");
  for (const float c : model.positions_mm)
    if (!std::isfinite(c)) return refuse("the model has a non-finite coordinate");
  for (const std::uint32_t i : model.indices)
    if (i >= vertices) return refuse(fmt::format("model index {} is past its {} vertices", i, vertices));
  if (cloud.size() % 3 != 0 || cloud.size() / 3 < kMinCloudPoints)
    return refuse(fmt::format("the cloud needs at least {} points of 3 coordinates", kMinCloudPoints));
  for (const double c : cloud)
    if (!std::isfinite(c)) return refuse("the cloud has a non-finite coordinate");
  if (!registration::is_similarity(initial))
    return refuse("the initial transform is not a finite proper rotation with a positive scale");
  if (o.max_iterations == 0 || !(o.trim_fraction > 0.0 && o.trim_fraction <= 1.0) ||
      !(o.tolerance_mm > 0.0) || !(o.tolerance_deg > 0.0) || !(o.robust_scale_factor > 0.0) ||
      !(o.min_scale_mm > 0.0) || !(o.max_distance_mm > 0.0))
    return refuse("ICP options: iterations >= 1, trim_fraction in (0, 1], tolerances, scales and "
                  "max_distance_mm > 0");
  return std::nullopt;
}

struct Correspondence {
  Eigen::Vector3d point;  // cloud point in model space
  Eigen::Vector3d vertex, normal;
  double distance_mm;     // to the vertex
  double residual_mm;     // signed, along the normal
  double weight = 0.0;
};

double median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Closest vertex of each point, the closest trim_fraction kept (and none past
// max_distance_mm), each weighted by Tukey's biweight of its residual.
std::vector<Correspondence> correspond(const SurfaceIndex& index, const Eigen::Matrix3Xd& cloud_model,
                                       const IcpOptions& o) {
  std::vector<Correspondence> all;
  all.reserve(static_cast<std::size_t>(cloud_model.cols()));
  for (Eigen::Index i = 0; i < cloud_model.cols(); ++i) {
    const SurfaceIndex::Nearest n = index.nearest(cloud_model.col(i));
    if (n.distance_mm > o.max_distance_mm || n.normal.isZero()) continue;
    all.push_back({cloud_model.col(i), n.vertex, n.normal, n.distance_mm,
                   n.normal.dot(cloud_model.col(i) - n.vertex)});
  }
  const auto keep = static_cast<std::size_t>(std::ceil(o.trim_fraction * static_cast<double>(all.size())));
  if (keep < all.size()) {
    std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(keep), all.end(),
                     [](const Correspondence& a, const Correspondence& b) { return a.distance_mm < b.distance_mm; });
    all.resize(keep);
  }
  if (all.empty()) return all;
  std::vector<double> magnitudes;
  for (const Correspondence& c : all) magnitudes.push_back(std::abs(c.residual_mm));
  const double sigma = 1.4826 * median(magnitudes);  // MAD about 0: residuals centre on the surface
  const double scale = std::max(o.robust_scale_factor * sigma, o.min_scale_mm);
  for (Correspondence& c : all) {
    const double u = c.residual_mm / scale;
    c.weight = std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
  }
  return all;
}

// The small rigid motion that best moves the points onto their tangent
// planes, linearised: minimises sum w (n.(p + w x (p - c) + t - v))^2, with
// the rotation about the points' centroid c and its rows scaled by their RMS
// radius so the six unknowns are comparable (and the rank check meaningful).
struct Step {
  Eigen::Isometry3d motion;
  double angle_deg;  // of its rotation
  double shift_mm;   // how far it moves the points' centroid
};

std::optional<Step> solve_step(const std::vector<Correspondence>& pairs) {
  double total = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Correspondence& c : pairs) {
    centroid += c.weight * c.point;
    total += c.weight;
  }
  if (total <= 0.0) return std::nullopt;
  centroid /= total;
  double spread = 0.0;
  for (const Correspondence& c : pairs) spread += c.weight * (c.point - centroid).squaredNorm();
  const double radius = std::sqrt(spread / total);
  if (!(radius > 0.0)) return std::nullopt;

  Eigen::Matrix<double, 6, 6> normal_matrix = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  for (const Correspondence& c : pairs) {
    if (c.weight <= 0.0) continue;
    Eigen::Matrix<double, 6, 1> row;
    row << (c.point - centroid).cross(c.normal) / radius, c.normal;
    normal_matrix.noalias() += c.weight * row * row.transpose();
    rhs.noalias() -= c.weight * c.residual_mm * row;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(normal_matrix);
  const Eigen::Matrix<double, 6, 1> values = eigen.eigenvalues();
  if (!(values(0) > kMinConditioning * values(5))) return std::nullopt;
  const Eigen::Matrix<double, 6, 1> step = normal_matrix.ldlt().solve(rhs);
  if (!step.allFinite()) return std::nullopt;

  const Eigen::Vector3d rotation = step.head<3>() / radius;
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  if (rotation.norm() > 0.0)
    motion.linear() = Eigen::AngleAxisd(rotation.norm(), rotation.normalized()).toRotationMatrix();
  motion.translation() = step.tail<3>() + centroid - motion.linear() * centroid;
  return Step{motion, rotation.norm() * 180.0 / M_PI, step.tail<3>().norm()};
}

}  // namespace

Result<IcpResult> refine_on_surface(const SurfaceModel& model, const std::vector<double>& cloud_world_mm,
                                    const RigidTransform& initial, const IcpOptions& options) {
  if (auto e = check_inputs(model, cloud_world_mm, initial, options)) return *e;
  const SurfaceIndex index(model);
  const Eigen::Map<const Eigen::Matrix3Xd> cloud_world(cloud_world_mm.data(), 3,
                                                        static_cast<Eigen::Index>(cloud_world_mm.size() / 3));
  // The state is world to model: the cloud moves onto the fixed model, the
  // model's k-d tree is built once. A scale in `initial` is kept.
  const RigidTransform start = initial.inverse();
  Eigen::Isometry3d world_to_model_rigid = Eigen::Isometry3d::Identity();
  world_to_model_rigid.linear() = registration::rotation_of(start);
  world_to_model_rigid.translation() = registration::to_eigen(start.translation_mm);
  const double scale = start.scale;

  IcpResult result;
  std::vector<Correspondence> pairs;
  for (result.iterations = 1; result.iterations <= options.max_iterations; ++result.iterations) {
    const Eigen::Matrix3Xd cloud_model =
        (world_to_model_rigid.linear() * (scale * cloud_world)).colwise() + world_to_model_rigid.translation();
    pairs = correspond(index, cloud_model, options);
    const auto step = solve_step(pairs);
    if (!step)
      return refuse("ICP: the cloud does not constrain all six degrees of freedom (a plane, a line, or no "
                    "point near the surface?)");
    world_to_model_rigid = step->motion * world_to_model_rigid;
    if (step->angle_deg < options.tolerance_deg && step->shift_mm < options.tolerance_mm) {
      result.converged = true;
      break;
    }
  }
  result.iterations = std::min(result.iterations, options.max_iterations);

  // Statistics of the final pose's correspondences.
  const Eigen::Matrix3Xd cloud_model =
      (world_to_model_rigid.linear() * (scale * cloud_world)).colwise() + world_to_model_rigid.translation();
  pairs = correspond(index, cloud_model, options);
  double sum = 0.0;
  std::size_t inliers = 0;
  for (const Correspondence& c : pairs)
    if (c.weight > 0.0) {
      sum += c.residual_mm * c.residual_mm;
      ++inliers;
    }
  result.rms_mm = inliers ? std::sqrt(sum / static_cast<double>(inliers)) : 0.0;
  result.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(cloud_world.cols());
  const RigidTransform world_to_model =
      registration::make_transform(world_to_model_rigid.linear(), world_to_model_rigid.translation(), scale);
  result.model_to_world = world_to_model.inverse();
  return result;
}

}  // namespace lungstream::sdk
