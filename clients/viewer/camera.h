// Camera and stereo maths, as OpenXR gives it: a view matrix from world
// millimetres to the eye (the eye looks down -Z, +Y up), an asymmetric field of
// view (XrFovf: left, right, up, down angles; left and down negative), and the
// two eyes of a head at +-IPD/2 along the head's X axis.
#pragma once

#include <array>
#include <string_view>

#include "lungstream/mesh/mesh.h"
#include "lungstream/result.h"

namespace lungstream::viewer {

// Row-major: m[row * 4 + column]; a point p maps to m * (p, 1).
using Matrix4 = std::array<double, 16>;

struct FieldOfView {
  double left_rad = 0, right_rad = 0, up_rad = 0, down_rad = 0;
};

struct EyeView {
  Matrix4 eye_from_world;
  FieldOfView fov;
};

enum class Eye { mono, left, right };
std::string_view eye_name(Eye eye);

Matrix4 multiply(const Matrix4& a, const Matrix4& b);
Matrix4 translation(double x, double y, double z);

// Vulkan clip space from the eye: x right, y down in the image (so +Y in the eye
// is up), depth 0 at near and 1 at far. Expects 0 < near < far.
Matrix4 projection(const FieldOfView& fov, double near_mm, double far_mm);

// The view of one eye from the head's view: left at -ipd/2, right at +ipd/2
// along the head's X axis; mono is the head itself.
Matrix4 eye_from_head(Eye eye, double ipd_mm);

// The eye's position in the space `eye_from_space` maps from: a rigid view,
// or one with a uniform scale (the registration's).
std::array<double, 3> eye_position(const Matrix4& eye_from_world);

// The default camera: from the patient's front (anterior, -y in LPS) toward
// +y, +z (superior) up in the image, +x (patient left) to the image's right,
// at the distance where the bounding sphere of `box` fits the narrower half
// of `fov`.
Matrix4 front_view(const mesh::Bounds& box, const FieldOfView& fov);
// The same camera turned about the box's centre: `yaw` about +z (positive
// toward the patient's left), `pitch` down from above (positive looks down),
// pitch within +-85 degrees.
Matrix4 orbit_view(const mesh::Bounds& box, const FieldOfView& fov, double yaw_rad, double pitch_rad);

// A symmetric field of view with `vertical_half_deg` up and down and the
// horizontal half angle that keeps square pixels at width x height.
FieldOfView symmetric_fov(double vertical_half_deg, int width, int height);

// "m00,m01,...,m33": 16 finite numbers, row-major; the last row must be 0,0,0,1.
// Error (invalid_argument): one line naming the flag and what is wrong.
Result<Matrix4> parse_view_matrix(std::string_view text);
// "L,R,U,D" in degrees: -90 < L < R < 90 and -90 < D < U < 90.
Result<FieldOfView> parse_fov_degrees(std::string_view text);

}  // namespace lungstream::viewer
