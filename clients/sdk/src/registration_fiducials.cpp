// Paired-point registration: fiducials matched by name, checked, fitted
// (registration_point_fit.cpp), with FRE, residuals, leave-one-out outliers
// and the predicted TRE of Fitzpatrick, West and Maurer (1998), "Predicting
// error in rigid-body point-based registration", IEEE TMI 17(5).
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <unordered_map>

#include "registration_math.h"

namespace lungstream::sdk {
namespace {

using registration::Points;

Error refuse(std::string message) { return {ErrorCode::invalid_argument, std::move(message)}; }

// A model spread under this (RMS, mm) is one point; a second principal
// extent under kCollinearRatio of the first is a line. Either leaves the
// rotation about it undetermined.
constexpr double kCoincidentMm = 1e-3;
constexpr double kCollinearRatio = 1e-2;
// A mirrored 3D configuration: the best orthogonal map is a reflection and
// its third singular value is not noise of a (near) planar set.
constexpr double kReflectionRatio = 1e-2;

struct Pairs {
  std::vector<std::string> names;
  Points model, world;
  Eigen::VectorXd weights;
};

bool finite(const Point3& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

std::optional<Error> check_names(const std::vector<Fiducial>& set, const char* which) {
  std::set<std::string> seen;
  for (const Fiducial& f : set) {
    if (!seen.insert(f.name).second)
      return refuse(fmt::format("{} fiducial '{}' is given twice", which, f.name));
    if (!finite(f.position_mm))
      return refuse(fmt::format("{} fiducial '{}' has a non-finite coordinate", which, f.name));
  }
  return std::nullopt;
}

Result<Pairs> match(const std::vector<Fiducial>& model, const std::vector<Fiducial>& measured,
                    const std::vector<double>& weights) {
  if (auto e = check_names(model, "model")) return *e;
  if (auto e = check_names(measured, "measured")) return *e;
  if (!weights.empty() && weights.size() != measured.size())
    return refuse(fmt::format("{} weights for {} measured fiducials", weights.size(), measured.size()));
  std::unordered_map<std::string, const Fiducial*> by_name;
  for (const Fiducial& f : model) by_name[f.name] = &f;

  // A fiducial of weight 0 is checked but takes no part.
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    const Fiducial& m = measured[i];
    if (by_name.find(m.name) == by_name.end())
      return refuse(fmt::format("measured fiducial '{}' is not among the model's {}", m.name,
                                model.size()));
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!std::isfinite(w) || w < 0.0)
      return refuse(fmt::format("fiducial '{}' has weight {}: weights must be finite and >= 0", m.name, w));
    if (w > 0.0) used.push_back(i);
  }
  if (used.size() < 3)
    return refuse(fmt::format("{} fiducial pairs (of positive weight, matched by name): at least 3 are needed",
                              used.size()));
  Pairs pairs;
  const auto n = static_cast<Eigen::Index>(used.size());
  pairs.model.resize(3, n);
  pairs.world.resize(3, n);
  pairs.weights.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::size_t i = used[static_cast<std::size_t>(k)];
    pairs.names.push_back(measured[i].name);
    pairs.model.col(k) = registration::to_eigen(by_name[measured[i].name]->position_mm);
    pairs.world.col(k) = registration::to_eigen(measured[i].position_mm);
    pairs.weights(k) = weights.empty() ? 1.0 : weights[i];
  }
  return pairs;
}

std::optional<Error> check_spread(const Points& points, const Eigen::VectorXd& weights, const char* which) {
  const Eigen::Vector3d variances = registration::principal_axes(points, weights).variances;
  const double first = std::sqrt(std::max(variances(0), 0.0));
  const double second = std::sqrt(std::max(variances(1), 0.0));
  if (first < kCoincidentMm)
    return refuse(fmt::format("the {} fiducials coincide (RMS spread {:.3g} mm)", which, first));
  if (second < kCollinearRatio * first)
    return refuse(fmt::format("the {} fiducials are collinear (second principal extent {:.3g} mm, first "
                              "{:.3g} mm): the rotation about their line is undetermined",
                              which, second, first));
  return std::nullopt;
}

struct Fit {
  RigidTransform transform;
  double fre_mm = 0.0;
  double fle_rms_mm = 0.0;
  std::vector<double> residuals_mm;
};

double positive_count(const Eigen::VectorXd& weights) {
  return static_cast<double>((weights.array() > 0.0).count());
}

// <FRE^2> ~= (1 - p/(3N)) <FLE^2> for p fitted parameters (6 rigid, 7 with scale).
double fle_from_fre(double fre_mm, double n, bool scale) {
  const double parameters = scale ? 7.0 : 6.0;
  return fre_mm / std::sqrt(1.0 - parameters / (3.0 * n));
}

Result<Fit> fit(const Pairs& pairs, const Eigen::VectorXd& weights, const PairedPointOptions& options) {
  if (auto e = check_spread(pairs.model, weights, "model")) return *e;
  if (auto e = check_spread(pairs.world, weights, "measured")) return *e;
  const registration::PointFit point_fit =
      registration::fit_points(pairs.model, pairs.world, weights, options.estimate_scale);
  const Eigen::Vector3d& d = point_fit.singular_values;
  if (point_fit.reflection && d(2) > kReflectionRatio * d(0))
    return refuse("the measured fiducials are a mirror image of the model's (a reflection: left and "
                  "right swapped?)");
  Fit out;
  out.transform = point_fit.transform;
  double weighted_sum = 0.0;
  for (Eigen::Index i = 0; i < pairs.model.cols(); ++i) {
    const Point3 mapped = out.transform.apply(registration::to_point(pairs.model.col(i)));
    const double r = (registration::to_eigen(mapped) - pairs.world.col(i)).norm();
    out.residuals_mm.push_back(r);
    weighted_sum += weights(i) * r * r;
  }
  out.fre_mm = std::sqrt(weighted_sum / weights.sum());
  out.fle_rms_mm = options.fle_rms_mm > 0.0
                       ? options.fle_rms_mm
                       : fle_from_fre(out.fre_mm, positive_count(weights), options.estimate_scale);
  return out;
}

std::optional<Error> check_options(const PairedPointOptions& o) {
  if (!std::isfinite(o.fle_rms_mm) || o.fle_rms_mm < 0.0)
    return refuse(fmt::format("fle_rms_mm {} must be finite and >= 0", o.fle_rms_mm));
  if (!std::isfinite(o.outlier_sigmas) || o.outlier_sigmas <= 0.0 || !std::isfinite(o.outlier_min_mm) ||
      o.outlier_min_mm < 0.0)
    return refuse("outlier_sigmas must be > 0 and outlier_min_mm >= 0, both finite");
  return std::nullopt;
}

void fill_configuration(const Pairs& pairs, const Eigen::VectorXd& weights, FiducialRegistration& out) {
  const Eigen::VectorXd used = (weights.array() > 0.0).cast<double>();
  const registration::PrincipalAxes axes = registration::principal_axes(pairs.model, used);
  out.centroid_mm = registration::to_point(axes.centroid);
  for (int k = 0; k < 3; ++k) {
    out.principal_axes[static_cast<std::size_t>(k)] = registration::to_point(axes.axes.col(k));
    // Squared distance from axis k is the variance along the other two.
    out.rms_axis_distance_mm[static_cast<std::size_t>(k)] =
        std::sqrt(axes.variances.sum() - axes.variances(k));
  }
}

struct LeftOut {
  double distance_mm = -1.0;  // from where the others put it; -1: no verdict
  double ratio = 0.0;         // to the RMS that FLE and TRE explain there
};

// Fiducial i against the transform the others (of positive weight in
// `active`) give.
LeftOut leave_out(const Pairs& pairs, const Eigen::VectorXd& active, Eigen::Index i,
                  const PairedPointOptions& options) {
  Eigen::VectorXd others = active;
  others(i) = 0.0;
  const Result<Fit> without = fit(pairs, others, options);
  if (!without) return {};  // the others alone are degenerate
  FiducialRegistration partial;
  partial.residuals.resize(static_cast<std::size_t>(positive_count(others)));
  partial.fle_rms_mm = without->fle_rms_mm;
  fill_configuration(pairs, others, partial);
  const Point3 target = registration::to_point(pairs.model.col(i));
  const double distance =
      (registration::to_eigen(without->transform.apply(target)) - pairs.world.col(i)).norm();
  const double tre = partial.predicted_tre_mm(target);
  const double expected = std::sqrt(without->fle_rms_mm * without->fle_rms_mm + tre * tre);
  return {distance, expected > 0.0 ? distance / expected : std::numeric_limits<double>::infinity()};
}

// Leave-one-out rounds: the fiducial farthest beyond what FLE and TRE explain
// is flagged and leaves the set, and the rest are judged again without it,
// so one bumped fiducial cannot make the others look wrong. At most half the
// fiducials are flagged, and five must remain to judge.
void flag_outliers(const Pairs& pairs, const PairedPointOptions& options, FiducialRegistration& out) {
  Eigen::VectorXd active = pairs.weights;
  const auto n = static_cast<std::size_t>(positive_count(active));
  for (std::size_t flagged = 0; positive_count(active) >= 5 && 2 * (flagged + 1) <= n; ++flagged) {
    Eigen::Index worst = -1;
    double worst_ratio = options.outlier_sigmas;
    for (Eigen::Index i = 0; i < pairs.model.cols(); ++i) {
      if (active(i) <= 0.0) continue;
      const LeftOut left = leave_out(pairs, active, i, options);
      FiducialResidual& r = out.residuals[static_cast<std::size_t>(i)];
      r.leave_one_out_mm = left.distance_mm;
      if (left.ratio > worst_ratio && left.distance_mm >= options.outlier_min_mm) {
        worst = i;
        worst_ratio = left.ratio;
      }
    }
    if (worst < 0) return;
    out.residuals[static_cast<std::size_t>(worst)].outlier = true;
    active(worst) = 0.0;
  }
}

}  // namespace

std::vector<std::string> FiducialRegistration::outliers() const {
  std::vector<std::string> names;
  for (const FiducialResidual& r : residuals)
    if (r.outlier) names.push_back(r.name);
  return names;
}

double FiducialRegistration::predicted_tre_mm(const Point3& target_model_mm) const {
  const Eigen::Vector3d offset = registration::to_eigen(target_model_mm) - registration::to_eigen(centroid_mm);
  double sum = 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    const double along = offset.dot(registration::to_eigen(principal_axes[k]));
    const double from_axis_squared = offset.squaredNorm() - along * along;
    sum += from_axis_squared / (rms_axis_distance_mm[k] * rms_axis_distance_mm[k]);
  }
  const double n = static_cast<double>(fiducials_used());
  return std::sqrt(fle_rms_mm * fle_rms_mm / n * (1.0 + sum / 3.0));
}

RegistrationStatus status_of(const FiducialRegistration& registration, double good_tre_mm) {
  const bool good =
      registration.outliers().empty() && registration.predicted_tre_mm(registration.centroid_mm) <= good_tre_mm;
  return {good ? RegistrationQuality::good : RegistrationQuality::poor, registration.fre_mm,
          static_cast<std::uint32_t>(registration.fiducials_used())};
}

Result<FiducialRegistration> register_fiducials(const std::vector<Fiducial>& model,
                                                const std::vector<Fiducial>& measured,
                                                const PairedPointOptions& options) {
  if (auto e = check_options(options)) return *e;
  Result<Pairs> pairs = match(model, measured, options.weights);
  if (!pairs) return pairs.error();
  const Result<Fit> all = fit(*pairs, pairs->weights, options);
  if (!all) return all.error();

  FiducialRegistration out;
  out.model_to_world = all->transform;
  out.fre_mm = all->fre_mm;
  out.fle_rms_mm = all->fle_rms_mm;
  out.fle_estimated = options.fle_rms_mm <= 0.0;
  for (std::size_t i = 0; i < pairs->names.size(); ++i)
    out.residuals.push_back({pairs->names[i], all->residuals_mm[i], -1.0, false});
  fill_configuration(*pairs, pairs->weights, out);
  flag_outliers(*pairs, options, out);
  return out;
}

}  // namespace lungstream::sdk
