// The registration over time: a tracked patient marker's pose history moves
// the model with the patient (interpolated at display times).
#include <fmt/format.h>

#include <cmath>
#include <algorithm>
#include <deque>
#include <optional>

#include "registration_math.h"

namespace lungstream::sdk {
namespace {

Error refuse(std::string message) { return {ErrorCode::invalid_argument, std::move(message)}; }

bool rigid(const RigidTransform& t) { return registration::is_similarity(t) && t.scale == 1.0; }

}  // namespace

RigidTransform interpolate_pose(const MarkerPose& a, const MarkerPose& b, std::int64_t time_ns) {
  const double span = static_cast<double>(b.time_ns - a.time_ns);
  const double f = span > 0.0 ? static_cast<double>(time_ns - a.time_ns) / span : 0.0;
  const Eigen::Quaterniond qa(registration::rotation_of(a.marker_to_world));
  const Eigen::Quaterniond qb(registration::rotation_of(b.marker_to_world));
  const Eigen::Vector3d ta = registration::to_eigen(a.marker_to_world.translation_mm);
  const Eigen::Vector3d tb = registration::to_eigen(b.marker_to_world.translation_mm);
  return registration::make_transform(qa.slerp(f, qb).toRotationMatrix(), ta + f * (tb - ta), 1.0);
}

struct RegistrationTracker::State {
  Options options;
  std::deque<MarkerPose> poses;
  std::optional<RigidTransform> model_to_marker;  // the registration, fixed to the marker
  std::uint64_t rejected = 0;

  Result<RigidTransform> marker_at(std::int64_t time_ns) const {
    if (poses.empty()) return refuse("no marker pose yet");
    if (time_ns < poses.front().time_ns)
      return refuse(fmt::format("time {} ns is before the pose history ({} ns)", time_ns, poses.front().time_ns));
    if (time_ns >= poses.back().time_ns) {
      if (time_ns - poses.back().time_ns > options.max_hold_ns)
        return refuse(fmt::format("the newest marker pose is {} ms older than time {} ns",
                                  (time_ns - poses.back().time_ns) / 1'000'000, time_ns));
      return poses.back().marker_to_world;
    }
    auto after = std::upper_bound(poses.begin(), poses.end(), time_ns,
                                  [](std::int64_t t, const MarkerPose& p) { return t < p.time_ns; });
    return interpolate_pose(*(after - 1), *after, time_ns);
  }
};

RegistrationTracker::RegistrationTracker(Options options) : state_(std::make_unique<State>()) {
  state_->options = options;
  if (state_->options.history < 2) state_->options.history = 2;  // interpolation needs two
}
RegistrationTracker::RegistrationTracker() : RegistrationTracker(Options{}) {}
RegistrationTracker::~RegistrationTracker() = default;
RegistrationTracker::RegistrationTracker(RegistrationTracker&&) noexcept = default;
RegistrationTracker& RegistrationTracker::operator=(RegistrationTracker&&) noexcept = default;

Result<bool> RegistrationTracker::add_pose(const MarkerPose& pose) {
  State& s = *state_;
  if (!rigid(pose.marker_to_world)) {
    ++s.rejected;
    return refuse("marker pose refused: not a finite rigid transform (orthonormal, determinant +1, scale 1)");
  }
  if (!s.poses.empty() && pose.time_ns <= s.poses.back().time_ns) {
    ++s.rejected;
    return refuse(fmt::format("marker pose refused: time {} ns is not after the newest ({} ns)", pose.time_ns,
                              s.poses.back().time_ns));
  }
  s.poses.push_back(pose);
  if (s.poses.size() > s.options.history) s.poses.pop_front();
  return true;
}

Result<bool> RegistrationTracker::set_registration(const RigidTransform& model_to_world, std::int64_t time_ns) {
  const Result<RigidTransform> marker = state_->marker_at(time_ns);
  if (!marker) return Error{marker.error().code, "registration not set: " + marker.error().message};
  state_->model_to_marker = marker->inverse().compose(model_to_world);
  return true;
}

Result<RigidTransform> RegistrationTracker::model_to_world(std::int64_t time_ns) const {
  if (!state_->model_to_marker) return refuse("no registration set");
  const Result<RigidTransform> marker = state_->marker_at(time_ns);
  if (!marker) return marker.error();
  return marker->compose(*state_->model_to_marker);
}

std::uint64_t RegistrationTracker::poses_rejected() const { return state_->rejected; }

}  // namespace lungstream::sdk
