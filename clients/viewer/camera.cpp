#include "camera.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace lungstream::viewer {
namespace {

// Comma-separated finite numbers; `flag` names the input in errors.
Result<std::vector<double>> parse_numbers(std::string_view text, std::string_view flag, std::size_t count) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string_view item = text.substr(start, comma - start);
    double value = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() || !std::isfinite(value))
      return invalid_argument(std::string(flag) + ": '" + std::string(item) + "' is not a finite number");
    values.push_back(value);
    start = comma + 1;
  }
  if (values.size() != count)
    return invalid_argument(std::string(flag) + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                            std::to_string(values.size()));
  return values;
}

double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

}  // namespace

std::string_view eye_name(Eye eye) {
  switch (eye) {
    case Eye::left: return "left";
    case Eye::right: return "right";
    case Eye::mono: break;
  }
  return "mono";
}

Matrix4 multiply(const Matrix4& a, const Matrix4& b) {
  Matrix4 m{};
  for (std::size_t r = 0; r < 4; ++r)
    for (std::size_t c = 0; c < 4; ++c)
      for (std::size_t k = 0; k < 4; ++k) m[r * 4 + c] += a[r * 4 + k] * b[k * 4 + c];
  return m;
}

Matrix4 translation(double x, double y, double z) { return {1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1}; }

Matrix4 projection(const FieldOfView& fov, double near_mm, double far_mm) {
  const double l = std::tan(fov.left_rad), r = std::tan(fov.right_rad);
  const double u = std::tan(fov.up_rad), d = std::tan(fov.down_rad);
  // x_ndc = (2 x / -z - (r + l)) / (r - l); y_ndc the same with the sign
  // flipped, because Vulkan's image y grows downwards.
  const double a = far_mm / (near_mm - far_mm);
  return {2 / (r - l), 0, (r + l) / (r - l), 0,
          0, -2 / (u - d), -(u + d) / (u - d), 0,
          0, 0, a, a * near_mm,
          0, 0, -1, 0};
}

Matrix4 eye_from_head(Eye eye, double ipd_mm) {
  // An eye at (+-ipd/2, 0, 0) in the head sees a head point p at p - eye.
  switch (eye) {
    case Eye::left: return translation(ipd_mm / 2, 0, 0);
    case Eye::right: return translation(-ipd_mm / 2, 0, 0);
    case Eye::mono: break;
  }
  return translation(0, 0, 0);
}

std::array<double, 3> eye_position(const Matrix4& m) {
  // p = -(sR)^T t / s^2 for eye_from_space = [sR t]; s^2 is a row's squared length.
  const double s2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
  std::array<double, 3> p{};
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t r = 0; r < 3; ++r) p[c] -= m[r * 4 + c] * m[r * 4 + 3] / s2;
  return p;
}

Matrix4 front_view(const mesh::Bounds& box, const FieldOfView& fov) { return orbit_view(box, fov, 0, 0); }

Matrix4 orbit_view(const mesh::Bounds& box, const FieldOfView& fov, double yaw_rad, double pitch_rad) {
  std::array<double, 3> centre{};
  double radius = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    centre[i] = (box.min[i] + box.max[i]) / 2;
    radius += (box.max[i] - box.min[i]) * (box.max[i] - box.min[i]) / 4;
  }
  radius = std::max(std::sqrt(radius), 1.0);
  const double half = std::min({-fov.left_rad, fov.right_rad, fov.up_rad, -fov.down_rad});
  const double distance = radius / std::sin(std::max(half, radians(5)));
  const double pitch = std::clamp(pitch_rad, radians(-85), radians(85));
  // The eye looks along f; its rows are its axes in the world: X = f x (+z),
  // Y = Z x X, Z = -f (at yaw and pitch 0: X = +x, Y = +z, Z = -y).
  const std::array<double, 3> f{std::sin(yaw_rad) * std::cos(pitch), std::cos(yaw_rad) * std::cos(pitch),
                                -std::sin(pitch)};
  const double horizontal = std::hypot(f[0], f[1]);
  const std::array<double, 3> x{f[1] / horizontal, -f[0] / horizontal, 0};
  const std::array<double, 3> z{-f[0], -f[1], -f[2]};
  const std::array<double, 3> y{z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]};
  const std::array<double, 3> eye{centre[0] - distance * f[0], centre[1] - distance * f[1],
                                  centre[2] - distance * f[2]};
  const auto dot = [&](const std::array<double, 3>& a) { return a[0] * eye[0] + a[1] * eye[1] + a[2] * eye[2]; };
  return {x[0], x[1], x[2], -dot(x), y[0], y[1], y[2], -dot(y), z[0], z[1], z[2], -dot(z), 0, 0, 0, 1};
}

FieldOfView symmetric_fov(double vertical_half_deg, int width, int height) {
  const double v = radians(vertical_half_deg);
  const double h = std::atan(std::tan(v) * width / height);
  return {-h, h, v, -v};
}

Result<Matrix4> parse_view_matrix(std::string_view text) {
  auto numbers = parse_numbers(text, "--view-matrix", 16);
  if (!numbers) return numbers.error();
  Matrix4 m{};
  std::copy(numbers->begin(), numbers->end(), m.begin());
  if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
    return invalid_argument("--view-matrix: the last row must be 0,0,0,1 (a rigid view, row-major)");
  return m;
}

Result<FieldOfView> parse_fov_degrees(std::string_view text) {
  auto numbers = parse_numbers(text, "--fov-deg", 4);
  if (!numbers) return numbers.error();
  const auto& n = *numbers;
  const auto inside = [](double a) { return a > -90 && a < 90; };
  if (!(inside(n[0]) && inside(n[1]) && inside(n[2]) && inside(n[3])) || n[0] >= n[1] || n[3] >= n[2])
    return invalid_argument("--fov-deg: expected L,R,U,D in degrees with -90 < L < R < 90 and -90 < D < U < 90");
  return FieldOfView{radians(n[0]), radians(n[1]), radians(n[2]), radians(n[3])};
}

}  // namespace lungstream::viewer
