// Registration: the transform from the model's space (the scan: LPS
// millimetres) to the headset's world, from fiducials measured on the
// patient, refined on a measured surface, and kept current from a tracked
// marker. Self-contained and C++17: no Eigen or nanoflann type shows here.
//
// Contract: every function returns an Error (invalid_argument, one line naming
// the input and the problem) for bad input and never throws for it. Nothing
// keeps a pointer to its arguments; results are owned values. The methods and
// formulas are in docs/registration.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lungstream/sdk/lungstream_sdk.h"
#include "lungstream/sdk/result.h"
#include "lungstream/sdk/stream.h"

namespace lungstream::sdk {

using Point3 = std::array<double, 3>;

// world = scale * rotation * model + translation_mm. rotation is proper
// (orthonormal, determinant +1), rows first.
struct LUNGSTREAM_SDK_API RigidTransform {
  std::array<std::array<double, 3>, 3> rotation{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  Point3 translation_mm{0, 0, 0};
  double scale = 1.0;

  Point3 apply(const Point3& model_mm) const;
  // This transform after `first`: (this * first)(p) = this(first(p)).
  RigidTransform compose(const RigidTransform& first) const;
  RigidTransform inverse() const;
  // Angle of the rotation, degrees in [0, 180].
  double rotation_angle_deg() const;
};

// ---------------------------------------------------------------------------
// Fiducial files

// A fiducials CSV: the header `name,x_mm,y_mm,z_mm` (or with `,weight`), then
// one row per fiducial; blank lines and lines starting with '#' are skipped.
struct FiducialTable {
  std::vector<Fiducial> fiducials;
  std::vector<double> weights;  // one per fiducial, or empty without a weight column
};
constexpr std::size_t kMaxFiducials = 1024;
constexpr std::size_t kMaxFiducialFileBytes = 1 << 20;
// Errors (one line naming `source` and the line): no or another header, a row
// with the wrong number of fields, an empty, repeated or over-long (64) name,
// a number that does not parse whole or is not finite, a negative weight,
// more than kMaxFiducials rows. Safe on untrusted text.
LUNGSTREAM_SDK_API Result<FiducialTable> parse_fiducials_csv(const std::string& text, const std::string& source);
// The same on a file; also an error when it cannot be read or is larger than
// kMaxFiducialFileBytes (checked before reading).
LUNGSTREAM_SDK_API Result<FiducialTable> read_fiducials_csv(const std::string& path);

// ---------------------------------------------------------------------------
// Paired-point registration

struct PairedPointOptions {
  bool estimate_scale = false;  // a uniform scale as well (Umeyama); rigid otherwise
  // One weight per measured fiducial, in its order (empty: all 1). Finite, >= 0,
  // and at least three of them positive.
  std::vector<double> weights;
  // The tracker's RMS fiducial localization error (3D, mm). 0: estimated from
  // the FRE, <FRE^2> ~= (1 - 2/N) <FLE^2> (1 - 7/(3N) with scale).
  double fle_rms_mm = 0.0;
  // Leave-one-out (N >= 5): a fiducial is an outlier when its distance from
  // where the others put it exceeds outlier_sigmas times the RMS expected
  // there (FLE and TRE) and at least outlier_min_mm. The worst is flagged
  // first and the rest judged again without it, while five remain and at
  // most half are flagged.
  double outlier_sigmas = 3.0;
  double outlier_min_mm = 1.0;
};

struct FiducialResidual {
  std::string name;
  double residual_mm = 0.0;       // |T(model) - measured| with every fiducial used
  // The same with T fitted without it (and without the outliers flagged
  // before it); -1 when N < 5 or the others alone are degenerate.
  double leave_one_out_mm = -1.0;
  bool outlier = false;
};

struct LUNGSTREAM_SDK_API FiducialRegistration {
  RigidTransform model_to_world;
  double fre_mm = 0.0;  // RMS of the residuals (weighted when weights were given)
  std::vector<FiducialResidual> residuals;  // one per fiducial used, in the measured order
  double fle_rms_mm = 0.0;   // the one TRE is predicted with
  bool fle_estimated = true;  // from the FRE, not given
  // The model fiducials' configuration, for TRE: centroid, principal axes
  // (rows) and each axis' RMS fiducial distance f_k.
  Point3 centroid_mm{0, 0, 0};
  std::array<Point3, 3> principal_axes{};
  Point3 rms_axis_distance_mm{0, 0, 0};

  std::size_t fiducials_used() const { return residuals.size(); }
  std::vector<std::string> outliers() const;
  // RMS target registration error expected at a model point (Fitzpatrick,
  // West and Maurer 1998): sqrt(FLE^2/N (1 + 1/3 sum_k d_k^2/f_k^2)).
  double predicted_tre_mm(const Point3& target_model_mm) const;
};

// Matches `measured` (world) to `model` by name and fits the least-squares
// transform. Errors: fewer than three pairs, a measured name the model lacks,
// a name given twice, a non-finite coordinate or weight, a negative weight,
// coincident or collinear fiducials (model or measured), measured fiducials
// that are a mirror image of the model's (a reflection), a bad option.
LUNGSTREAM_SDK_API Result<FiducialRegistration> register_fiducials(
    const std::vector<Fiducial>& model, const std::vector<Fiducial>& measured,
    const PairedPointOptions& options = {});

// ---------------------------------------------------------------------------
// Surface refinement (ICP)

struct SurfaceModel {
  std::vector<float> positions_mm;      // 3 per vertex
  std::vector<std::uint32_t> indices;   // triangle list (for the normals)
};

struct IcpOptions {
  std::size_t max_iterations = 60;
  // Converged when an iteration moves the cloud by less than this (rotation in
  // degrees and translation in mm both).
  double tolerance_mm = 1e-4;
  double tolerance_deg = 1e-4;
  // Trimming: only the closest trim_fraction of the correspondences count (a
  // partial view overlaps part of the model).
  double trim_fraction = 0.9;
  // Robust weights: Tukey's biweight on the point-to-plane distance, scale
  // robust_scale_factor times the MAD of the kept distances (at least
  // min_scale_mm).
  double robust_scale_factor = 4.685;
  double min_scale_mm = 0.05;
  // A correspondence farther than this is never used.
  double max_distance_mm = 50.0;
};

struct IcpResult {
  RigidTransform model_to_world;
  double rms_mm = 0.0;            // point-to-surface RMS of the inliers at the end
  double inlier_fraction = 0.0;   // cloud points kept (trimmed and weighted > 0)
  std::size_t iterations = 0;
  bool converged = false;
};

// Refines `initial` (model to world) so the model surface fits `cloud_world_mm`
// (3 per point) point-to-plane. Errors: a model without triangles, an index out
// of range, a non-finite coordinate, fewer than 6 cloud points, a bad option.
LUNGSTREAM_SDK_API Result<IcpResult> refine_on_surface(const SurfaceModel& model,
                                                       const std::vector<double>& cloud_world_mm,
                                                       const RigidTransform& initial,
                                                       const IcpOptions& options = {});

// ---------------------------------------------------------------------------
// What a client reports (ClientStatus.registration on the status topic)

enum class RegistrationQuality { not_registered = 1, poor = 2, good = 3 };
struct RegistrationStatus {
  RegistrationQuality quality = RegistrationQuality::not_registered;
  double fre_mm = 0.0;
  std::uint32_t fiducials_used = 0;
};
// good when no fiducial is an outlier and the predicted TRE at the
// fiducials' centroid is at most good_tre_mm; poor otherwise.
LUNGSTREAM_SDK_API RegistrationStatus status_of(const FiducialRegistration& registration,
                                                double good_tre_mm = 5.0);

// ---------------------------------------------------------------------------
// Tracking

struct MarkerPose {
  std::int64_t time_ns = 0;  // the caller's clock, the one display times are on
  RigidTransform marker_to_world;  // scale 1
};

// The registration over time. A patient marker's poses (tracker to world)
// move it: at a time t the model maps to the world by
// marker(t) * marker(t_reg)^-1 * registration. Poses are interpolated (linear
// in translation, slerp in rotation) in a short history. Not thread-safe:
// one caller at a time.
class LUNGSTREAM_SDK_API RegistrationTracker {
 public:
  struct Options {
    std::size_t history = 64;               // poses kept
    std::int64_t max_hold_ns = 100'000'000;  // past the newest pose, it is held this long
  };
  explicit RegistrationTracker(Options options);
  RegistrationTracker();
  ~RegistrationTracker();
  RegistrationTracker(RegistrationTracker&&) noexcept;
  RegistrationTracker& operator=(RegistrationTracker&&) noexcept;

  // Errors: a non-finite or non-rigid pose, a time not after the newest.
  Result<bool> add_pose(const MarkerPose& pose);
  // The registration was measured at `time_ns`: the marker's pose then is
  // interpolated from the history. Errors: no pose covers that time.
  Result<bool> set_registration(const RigidTransform& model_to_world, std::int64_t time_ns);
  // Model to world at a display time. Errors: no registration, or the time is
  // before the history or more than max_hold_ns after its newest pose.
  Result<RigidTransform> model_to_world(std::int64_t time_ns) const;
  std::uint64_t poses_rejected() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The marker's pose at a time from two poses around it (linear translation,
// slerp rotation); `a` and `b` in time order, a.time_ns <= time_ns <= b.time_ns.
LUNGSTREAM_SDK_API RigidTransform interpolate_pose(const MarkerPose& a, const MarkerPose& b, std::int64_t time_ns);

}  // namespace lungstream::sdk
