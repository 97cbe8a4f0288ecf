// lungstream-view as a user runs it (the path comes from CMake,
// LUNGSTREAM_VIEW_PROGRAM), the PNGs it writes, and the silhouette a mesh
// should have, rasterized on the CPU from the camera's numbers alone.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lungstream/mesh/mesh.h"

namespace lungstream::viewer::testing {

struct ProgramRun {
  int code = -1;
  std::string err;
};

// Runs the viewer with `args` in a shell, after `prefix` (a wrapper such as
// xvfb-run, or env); stderr is kept, stdout dropped.
ProgramRun run_viewer(const std::filesystem::path& dir, const std::string& args, const std::string& prefix = "");

struct Image {
  int width = 0, height = 0, channels = 0;  // channels 1 (grey) or 4 (RGBA)
  std::vector<std::uint8_t> pixels;         // rows top to bottom
};
// Reads a PNG as grey (channels 1) or RGBA (4); fails the test if it cannot.
Image read_png(const std::filesystem::path& path, int channels);

// The camera as the viewer's flags give it: a row-major world-to-eye matrix
// (the eye looks down -Z, +Y up) and tangents of the XrFovf angles.
struct Camera {
  std::array<double, 16> eye_from_world{};
  double tan_left = 0, tan_right = 0, tan_up = 0, tan_down = 0;
  double near_mm = 10;
  int width = 0, height = 0;
};

// A world point in the image: column and row in pixels (row 0 at the top),
// and its depth in front of the eye, mm.
std::array<double, 3> project(const Camera& camera, const std::array<double, 3>& world_mm);

// 1 where a triangle covers the pixel's centre (either winding), else 0.
std::vector<std::uint8_t> silhouette(const mesh::Mesh& mesh, const Camera& camera);

double intersection_over_union(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b);
// The mean column of the set pixels.
double centroid_x(const std::vector<std::uint8_t>& mask, int width);
// "m00,...,m33" for --view-matrix.
std::string matrix_flag(const std::array<double, 16>& m);

// A head looking at the lung's centre from `distance` mm in front of it
// (anterior, -y), turned `yaw` about the superior axis, +z up.
std::array<double, 16> look_at_lung(const mesh::Mesh& lung, double distance, double yaw);
// A square image of `pixels` with `half_deg` all round, and the viewer flags
// that give it (--width, --height, --fov-deg, --view-matrix).
Camera square_camera(const std::array<double, 16>& eye_from_world, int pixels, double half_deg);
std::string camera_flags(const Camera& camera, double half_deg);
// True where the RGBA image shows a fiducial marker's lit white (grey: the
// lung's colours are never) at a projected point (project()).
bool is_marker(const Image& rgba, const std::array<double, 3>& at);
bool is_marker_colour(const std::array<int, 3>& rgb);
// The RGB of every pixel DIR/STEM-mask.png covers, from DIR/STEM.png.
std::vector<std::array<int, 3>> lung_pixels(const std::filesystem::path& dir, const std::string& stem);
// viridis(0), the displacement colour at rest, as the head light shades it.
bool is_viridis_zero(const std::array<int, 3>& rgb);

}  // namespace lungstream::viewer::testing
