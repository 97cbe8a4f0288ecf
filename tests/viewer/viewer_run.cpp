#include "viewer_run.h"

#include <gtest/gtest.h>
#include <png.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace lungstream::viewer::testing {

ProgramRun run_viewer(const std::filesystem::path& dir, const std::string& args, const std::string& prefix) {
  const std::string err_path = (dir / "stderr").string();
  const std::string command =
      prefix + "'" + LUNGSTREAM_VIEW_PROGRAM + "' " + args + " > /dev/null 2> '" + err_path + "'";
  const int status = std::system(command.c_str());
  ProgramRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_path);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  return r;
}

Image read_png(const std::filesystem::path& path, int channels) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  Image image;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    ADD_FAILURE() << path << ": " << png.message;
    return image;
  }
  png.format = channels == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGBA;
  image.width = int(png.width);
  image.height = int(png.height);
  image.channels = channels;
  image.pixels.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) ADD_FAILURE() << path << ": " << png.message;
  return image;
}

std::array<double, 3> project(const Camera& c, const std::array<double, 3>& p) {
  const auto& m = c.eye_from_world;
  const double ex = m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3];
  const double ey = m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7];
  const double ez = m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11];
  const double u = ex / -ez, t = ey / -ez;
  return {(u - c.tan_left) / (c.tan_right - c.tan_left) * c.width, (c.tan_up - t) / (c.tan_up - c.tan_down) * c.height,
          -ez};
}

std::vector<std::uint8_t> silhouette(const mesh::Mesh& mesh, const Camera& c) {
  const std::size_t w = std::size_t(c.width), h = std::size_t(c.height);
  std::vector<std::uint8_t> mask(w * h, 0);
  // Each vertex in pixels: the tangent of its direction from the eye, placed
  // between the field of view's edges (row 0 at the top, where +Y points).
  std::vector<std::array<double, 2>> pixel(mesh.vertex_count());
  std::vector<bool> in_front(mesh.vertex_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const std::array<double, 3> at = project(c, {mesh.positions[3 * v], mesh.positions[3 * v + 1],
                                                 mesh.positions[3 * v + 2]});
    in_front[v] = at[2] > c.near_mm;
    pixel[v] = {at[0], at[1]};
  }
  for (std::size_t f = 0; f < mesh.triangle_count(); ++f) {
    const std::uint32_t* t = &mesh.indices[3 * f];
    if (!in_front[t[0]] || !in_front[t[1]] || !in_front[t[2]]) continue;
    const auto &a = pixel[t[0]], &b = pixel[t[1]], &p = pixel[t[2]];
    const double area = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    if (area == 0) continue;
    const auto clampi = [](double v, std::size_t hi) { return std::size_t(std::clamp(v, 0.0, double(hi))); };
    const std::size_t x0 = clampi(std::floor(std::min({a[0], b[0], p[0]})), w), x1 = clampi(std::ceil(std::max({a[0], b[0], p[0]})), w);
    const std::size_t y0 = clampi(std::floor(std::min({a[1], b[1], p[1]})), h), y1 = clampi(std::ceil(std::max({a[1], b[1], p[1]})), h);
    for (std::size_t py = y0; py < y1; ++py)
      for (std::size_t px = x0; px < x1; ++px) {
        const double sx = double(px) + 0.5, sy = double(py) + 0.5;
        const double e0 = ((b[0] - a[0]) * (sy - a[1]) - (b[1] - a[1]) * (sx - a[0])) / area;
        const double e1 = ((p[0] - b[0]) * (sy - b[1]) - (p[1] - b[1]) * (sx - b[0])) / area;
        const double e2 = ((a[0] - p[0]) * (sy - p[1]) - (a[1] - p[1]) * (sx - p[0])) / area;
        if (e0 >= 0 && e1 >= 0 && e2 >= 0) mask[py * w + px] = 1;
      }
  }
  return mask;
}

double intersection_over_union(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    both += (a[i] && b[i]);
    either += (a[i] || b[i]);
  }
  return either == 0 ? 0.0 : double(both) / double(either);
}

double centroid_x(const std::vector<std::uint8_t>& mask, int width) {
  double sum = 0, count = 0;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) {
      sum += double(i % std::size_t(width)) + 0.5;
      ++count;
    }
  return count == 0 ? 0.0 : sum / count;
}

std::string matrix_flag(const std::array<double, 16>& m) {
  std::ostringstream s;
  s.precision(17);
  for (std::size_t i = 0; i < 16; ++i) s << (i ? "," : "") << m[i];
  return s.str();
}

// A head looking at the lung's centre from `distance` mm in front of it,
// turned `yaw` about the superior axis, +z up.
std::array<double, 16> look_at_lung(const mesh::Mesh& lung, double distance, double yaw) {
  const mesh::Bounds box = mesh::bounds(lung.positions);
  const double cx = (box.min[0] + box.max[0]) / 2, cy = (box.min[1] + box.max[1]) / 2,
               cz = (box.min[2] + box.max[2]) / 2;
  // Eye axes in the world: forward f = (sin yaw, cos yaw, 0), X = (cos yaw, -sin yaw, 0), Y = +z, Z = -f.
  const double s = std::sin(yaw), c = std::cos(yaw);
  const std::array<double, 3> eye{cx - distance * s, cy - distance * c, cz};
  const std::array<double, 3> X{c, -s, 0}, Y{0, 0, 1}, Z{-s, -c, 0};
  const auto dot = [&](const std::array<double, 3>& a) { return a[0] * eye[0] + a[1] * eye[1] + a[2] * eye[2]; };
  return {X[0], X[1], X[2], -dot(X), Y[0], Y[1], Y[2], -dot(Y), Z[0], Z[1], Z[2], -dot(Z), 0, 0, 0, 1};
}

Camera square_camera(const std::array<double, 16>& eye_from_world, int pixels, double half_deg) {
  Camera camera;
  camera.eye_from_world = eye_from_world;
  camera.tan_left = camera.tan_down = -std::tan(half_deg * std::numbers::pi / 180);
  camera.tan_right = camera.tan_up = std::tan(half_deg * std::numbers::pi / 180);
  camera.width = camera.height = pixels;
  return camera;
}

std::string camera_flags(const Camera& c, double half_deg) {
  const std::string h = std::to_string(half_deg);
  return " --width " + std::to_string(c.width) + " --height " + std::to_string(c.height) + " --fov-deg=-" + h + "," +
         h + "," + h + ",-" + h + " --view-matrix=" + matrix_flag(c.eye_from_world);
}

bool is_marker(const Image& rgba, const std::array<double, 3>& at) {
  if (!(at[0] >= 0 && at[0] < rgba.width && at[1] >= 0 && at[1] < rgba.height)) return false;
  const std::uint8_t* p = &rgba.pixels[4 * (std::size_t(at[1]) * std::size_t(rgba.width) + std::size_t(at[0]))];
  return is_marker_colour({p[0], p[1], p[2]});
}

bool is_marker_colour(const std::array<int, 3>& p) {
  return p[0] > 60 && std::abs(p[0] - p[1]) + std::abs(p[0] - p[2]) <= 6;
}

std::vector<std::array<int, 3>> lung_pixels(const std::filesystem::path& dir, const std::string& stem) {
  const Image rgba = read_png(dir / (stem + ".png"), 4);
  const Image mask = read_png(dir / (stem + "-mask.png"), 1);
  std::vector<std::array<int, 3>> out;
  for (std::size_t i = 0; i < mask.pixels.size(); ++i)
    if (mask.pixels[i] > 127) out.push_back({rgba.pixels[4 * i], rgba.pixels[4 * i + 1], rgba.pixels[4 * i + 2]});
  return out;
}

// viridis(0) is dark purple, (0.278, 0.005, 0.334): shading scales it, so green
// stays near zero and blue near 1.2 times red.
bool is_viridis_zero(const std::array<int, 3>& p) {
  return p[0] >= 8 && p[1] <= 2 + p[0] / 20 && std::abs(double(p[2]) / p[0] - 1.2) < 0.15;
}

}  // namespace lungstream::viewer::testing
