#include "marker_replay.h"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace lungstream::client {
namespace {

constexpr const char* kHeader = "time_s,qw,qx,qy,qz,x_mm,y_mm,z_mm";

// A unit quaternion (w, x, y, z) as a rotation matrix, rows first.
std::array<std::array<double, 3>, 3> rotation_of(double w, double x, double y, double z) {
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}

// Eight comma-separated numbers, each parsed whole and finite.
std::optional<std::string> parse_row(const std::string& line, std::array<double, 8>& out) {
  std::size_t field = 0, begin = 0;
  for (;;) {
    const std::size_t end = std::min(line.find(',', begin), line.size());
    if (field == out.size()) return "more than 8 fields";
    const char* first = line.data() + begin;
    const char* last = line.data() + end;
    const auto [ptr, ec] = std::from_chars(first, last, out[field]);
    if (ec != std::errc() || ptr != last || first == last)
      return "field " + std::to_string(field + 1) + " '" + std::string(first, last) + "' is not a number";
    if (!std::isfinite(out[field])) return "field " + std::to_string(field + 1) + " is not finite";
    ++field;
    if (end == line.size()) break;
    begin = end + 1;
  }
  if (field != out.size()) return std::to_string(field) + " fields, 8 needed";
  return std::nullopt;
}

}  // namespace

Result<std::vector<sdk::MarkerPose>> read_marker_poses(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return io_error("--marker-poses: cannot read " + path + ": " + ec.message());
  if (size > kMaxMarkerPoseFileBytes)
    return io_error("--marker-poses " + path + ": larger than " + std::to_string(kMaxMarkerPoseFileBytes) + " bytes");
  std::ifstream in(path);
  if (!in) return io_error("--marker-poses: cannot read " + path);
  auto refuse = [&](std::size_t line, const std::string& why) {
    return parse_error("--marker-poses " + path + ":" + std::to_string(line) + ": " + why);
  };
  std::string line;
  std::size_t number = 0;
  std::vector<sdk::MarkerPose> poses;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != kHeader) return refuse(number, std::string("the header must be ") + kHeader);
      header = true;
      continue;
    }
    std::array<double, 8> v{};
    if (const auto why = parse_row(line, v)) return refuse(number, *why);
    if (poses.size() == kMaxMarkerPoses) return refuse(number, "more than " + std::to_string(kMaxMarkerPoses) + " poses");
    if (v[0] < 0 || v[0] > 86'400) return refuse(number, "time_s must be in [0, 86400]");
    const auto time_ns = static_cast<std::int64_t>(std::llround(v[0] * 1e9));
    if (!poses.empty() && time_ns <= poses.back().time_ns)
      return refuse(number, "time_s is not after the previous row's");
    const double norm = std::sqrt(v[1] * v[1] + v[2] * v[2] + v[3] * v[3] + v[4] * v[4]);
    if (std::abs(norm - 1) > 1e-3) return refuse(number, "the quaternion's norm is " + std::to_string(norm) + ", not 1");
    sdk::MarkerPose pose;
    pose.time_ns = time_ns;
    pose.marker_to_world.rotation = rotation_of(v[1] / norm, v[2] / norm, v[3] / norm, v[4] / norm);
    pose.marker_to_world.translation_mm = {v[5], v[6], v[7]};
    poses.push_back(pose);
  }
  if (!header) return parse_error("--marker-poses " + path + ": no header (" + kHeader + ")");
  if (poses.empty()) return parse_error("--marker-poses " + path + ": no poses");
  return poses;
}

Result<std::unique_ptr<MarkerReplay>> MarkerReplay::open(const std::string& path, std::int64_t start_ns) {
  auto poses = read_marker_poses(path);
  if (!poses) return poses.error();
  // The whole file is known: keep all of it, and hold the last pose to the end.
  sdk::RegistrationTracker tracker({poses->size() + 1, std::numeric_limits<std::int64_t>::max() / 4});
  for (sdk::MarkerPose pose : *poses) {
    pose.time_ns += start_ns;
    if (const sdk::Result<bool> added = tracker.add_pose(pose); !added)
      return parse_error("--marker-poses " + path + ": " + added.error().message);
  }
  const std::int64_t first = start_ns + poses->front().time_ns;
  return std::unique_ptr<MarkerReplay>(new MarkerReplay(std::move(tracker), start_ns, first));
}

Status MarkerReplay::set_registration(const sdk::RigidTransform& model_to_world) {
  const std::lock_guard lock(mutex_);
  if (const sdk::Result<bool> set = tracker_.set_registration(model_to_world, first_pose_ns_); !set)
    return invalid_argument("--marker-poses: " + set.error().message);
  return Ok{};
}

std::optional<sdk::RigidTransform> MarkerReplay::model_to_world(std::int64_t display_ns) const {
  const std::lock_guard lock(mutex_);
  const sdk::Result<sdk::RigidTransform> t = tracker_.model_to_world(display_ns);
  if (!t) return std::nullopt;
  return *t;
}

}  // namespace lungstream::client
