// --marker-poses: a tracked patient marker's poses, replayed against the
// client's display clock from the program's start, moving the registration
// (--register-fiducials, measured at the first pose's time) as the patient
// moves. The CSV has the header `time_s,qw,qx,qy,qz,x_mm,y_mm,z_mm`: seconds
// from the start, the marker-to-world rotation as a unit quaternion and its
// translation in world mm; blank lines and lines starting with '#' are
// skipped.
//
// Contract: open returns a parse Error (the file and line named) for a bad
// header, a row without exactly eight numbers, a number that does not parse
// whole or is not finite, a time < 0, > 86400 or not after the previous
// row's, a quaternion whose norm is not within 1e-3 of 1, no rows, more than
// kMaxMarkerPoses rows; an io Error when it cannot be read or is larger than
// kMaxMarkerPoseFileBytes (checked before reading). Safe on untrusted files.
// The other calls are thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lungstream/result.h"
#include "lungstream/sdk/registration.h"

namespace lungstream::client {

constexpr std::size_t kMaxMarkerPoses = 100'000;
constexpr std::size_t kMaxMarkerPoseFileBytes = 16 << 20;

// The poses of a file, times in ns from its zero.
Result<std::vector<sdk::MarkerPose>> read_marker_poses(const std::string& path);

class MarkerReplay {
 public:
  // Poses at start_ns + their time, on the display clock.
  static Result<std::unique_ptr<MarkerReplay>> open(const std::string& path, std::int64_t start_ns);

  // The registration, measured when the first pose was.
  Status set_registration(const sdk::RigidTransform& model_to_world);
  // Model to world at a display time; none before a registration or before
  // the first pose (the newest is held after the last).
  std::optional<sdk::RigidTransform> model_to_world(std::int64_t display_ns) const;
  std::int64_t start_ns() const { return start_ns_; }

 private:
  MarkerReplay(sdk::RegistrationTracker tracker, std::int64_t start_ns, std::int64_t first_pose_ns)
      : tracker_(std::move(tracker)), start_ns_(start_ns), first_pose_ns_(first_pose_ns) {}
  mutable std::mutex mutex_;  // the tracker is one caller at a time; display and main threads share it
  sdk::RegistrationTracker tracker_;
  std::int64_t start_ns_;
  std::int64_t first_pose_ns_;
};

}  // namespace lungstream::client
