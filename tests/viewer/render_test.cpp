// lungstream-view --offscreen on lavapipe, checked against what the camera's
// numbers predict: the silhouette rasterized on the CPU, the eyes' parallax,
// the displacement colours at rest and the lung's growth with a breath.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "test_files.h"
#include "viewer_run.h"

namespace lungstream::viewer::testing {
namespace {

namespace fs = std::filesystem;
using mesh::testing::TempDir;

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180; }

mesh::Mesh small_lung() {
  auto loaded = mesh::open_source("builtin:5000", {});
  EXPECT_TRUE(loaded.ok());
  return loaded->mesh;
}

std::vector<std::uint8_t> mask_of(const fs::path& path) {
  Image image = read_png(path, 1);
  for (std::uint8_t& p : image.pixels) p = p > 127 ? 1 : 0;
  return image.pixels;
}

std::size_t covered(const std::vector<std::uint8_t>& mask) {
  std::size_t n = 0;
  for (std::uint8_t p : mask) n += p;
  return n;
}

TEST(ViewerRender, MaskMatchesTheCpuSilhouetteOfTheSameCamera) {
  TempDir dir;
  const mesh::Mesh lung = small_lung();
  Camera camera;
  camera.eye_from_world = look_at_lung(lung, 700, deg(25));
  camera.tan_left = std::tan(deg(-24));
  camera.tan_right = std::tan(deg(18));
  camera.tan_up = std::tan(deg(21));
  camera.tan_down = std::tan(deg(-27));
  camera.width = 256;
  camera.height = 224;
  const ProgramRun r = run_viewer(dir.path(), "-q --mesh builtin:5000 --offscreen --mask --width 256 --height 224 --out '" +
                                           dir.path().string() + "' --fov-deg=-24,18,21,-27 --view-matrix=" +
                                           matrix_flag(camera.eye_from_world));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rendered = mask_of(dir / "frame-0000-mono-mask.png");
  const auto expected = silhouette(lung, camera);
  ASSERT_EQ(rendered.size(), expected.size());
  EXPECT_GT(covered(expected), rendered.size() / 10);  // the lung fills a good part of the image
  EXPECT_GE(intersection_over_union(rendered, expected), 0.98);
}

TEST(ViewerRender, TheEyesDifferByTheParallaxOfTheIpd) {
  TempDir dir;
  const mesh::Mesh lung = small_lung();
  const double distance = 600, ipd = 63, half = deg(30);
  Camera camera;
  camera.eye_from_world = look_at_lung(lung, distance, 0);
  camera.tan_left = camera.tan_down = -std::tan(half);
  camera.tan_right = camera.tan_up = std::tan(half);
  camera.width = camera.height = 256;
  const ProgramRun r = run_viewer(dir.path(), "-q --mesh builtin:5000 --offscreen --mask --width 256 --height 256 --eye both "
                                       "--fov-deg=-30,30,30,-30 --ipd-mm 63 --out '" +
                                           dir.path().string() + "' --view-matrix=" + matrix_flag(camera.eye_from_world));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto left = mask_of(dir / "frame-0000-left-mask.png"), right = mask_of(dir / "frame-0000-right-mask.png");
  const double shift = centroid_x(left, 256) - centroid_x(right, 256);
  // The CPU silhouettes of eyes at -+ipd/2 along the head's X axis.
  Camera left_eye = camera, right_eye = camera;
  left_eye.eye_from_world[3] += ipd / 2;
  right_eye.eye_from_world[3] -= ipd / 2;
  const double predicted = centroid_x(silhouette(lung, left_eye), 256) - centroid_x(silhouette(lung, right_eye), 256);
  EXPECT_NEAR(shift, predicted, 0.5);
  // About ipd / depth in tangent units: the left eye sees the lung further right.
  const double pixels_per_tangent = 256 / (2 * std::tan(half));
  EXPECT_NEAR(shift, ipd / distance * pixels_per_tangent, 0.15 * ipd / distance * pixels_per_tangent);
  EXPECT_GE(intersection_over_union(left, silhouette(lung, left_eye)), 0.98);
}

TEST(ViewerRender, DisplacementIsZeroAtRestAndGrowsWithABreath) {
  TempDir dir;
  const std::string out = dir.path().string();
  ProgramRun r = run_viewer(dir.path(), "-q --mesh builtin:5000 --offscreen --mask --width 128 --height 128 --colour "
                                 "displacement --out '" + out + "/rest'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rest = lung_pixels(dir / "rest", "frame-0000-mono");
  ASSERT_GT(rest.size(), 1000u);
  std::size_t zero = 0;
  for (const auto& p : rest) zero += is_viridis_zero(p);
  EXPECT_EQ(zero, rest.size());

  // At peak inhalation (1.33 s of the default 4 s breath, I:E 1:2) the base moves by several mm.
  r = run_viewer(dir.path(), "-q --mesh builtin:5000 --breathe --offscreen --mask --width 128 --height 128 --colour "
                      "displacement --displacement-max-mm 10 --start-s 1.33 --out '" + out + "/peak'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto peak = lung_pixels(dir / "peak", "frame-0000-mono");
  std::size_t moved = 0;
  for (const auto& p : peak) moved += p[1] > p[0];  // viridis turns green from about 0.3
  EXPECT_GT(moved, peak.size() / 10);
}

struct FrameRow {
  int seq;
  double time_s, volume_ml;
  int phase;
};

std::vector<FrameRow> read_frames(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "seq,time_s,volume_ml,phase");
  std::vector<FrameRow> rows;
  while (std::getline(in, line)) {
    FrameRow row{};
    char comma = 0;
    std::istringstream s(line);
    s >> row.seq >> comma >> row.time_s >> comma >> row.volume_ml >> comma >> row.phase;
    rows.push_back(row);
  }
  return rows;
}

TEST(ViewerRender, PeakInhalationCoversMorePixelsThanEndExhalation) {
  TempDir dir;
  const ProgramRun r = run_viewer(dir.path(), "-q --mesh builtin:5000 --breathe --offscreen --mask --width 128 --height 128 "
                                       "--frames 6 --every-s 0.6667 --colour phase --stats-json '" +
                                           (dir / "stats.json").string() + "' --out '" + dir.path().string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_frames(dir / "frames.csv");
  ASSERT_EQ(rows.size(), 6u);
  const auto by_volume = [](const FrameRow& a, const FrameRow& b) { return a.volume_ml < b.volume_ml; };
  const FrameRow low = *std::min_element(rows.begin(), rows.end(), by_volume);
  const FrameRow high = *std::max_element(rows.begin(), rows.end(), by_volume);
  EXPECT_GT(high.volume_ml - low.volume_ml, 300.0);  // most of the 500 ml tidal volume
  const auto stem = [](int seq) { return "frame-000" + std::to_string(seq) + "-mono-mask.png"; };
  EXPECT_GT(covered(mask_of(dir / stem(high.seq))), covered(mask_of(dir / stem(low.seq))));
  std::ifstream stats(dir / "stats.json");
  std::stringstream text;
  text << stats.rdbuf();
  for (const char* key : {"\"frames_rendered\":6", "\"render_ms\":{\"p50\"", "\"sample_ms\":{\"p50\"",
                          "\"depicts_to_submit_ms\""})
    EXPECT_NE(text.str().find(key), std::string::npos) << key << " in " << text.str();
}

// A registration as `lungstream-register fiducials --json` writes it: 20
// degrees about +z, a shift and a scale of 1.1.
struct Registration {
  double angle = deg(20), scale = 1.1;
  std::array<double, 3> translation_mm{30, -15, 25};
  std::array<double, 3> apply(const std::array<double, 3>& p) const {
    const double c = std::cos(angle), s = std::sin(angle);
    return {scale * (c * p[0] - s * p[1]) + translation_mm[0], scale * (s * p[0] + c * p[1]) + translation_mm[1],
            scale * p[2] + translation_mm[2]};
  }
  void write(const fs::path& path) const {
    const double c = std::cos(angle), s = std::sin(angle);
    std::ofstream(path) << std::setprecision(17) << "{\"rotation\": [[" << c << ", " << -s << ", 0], [" << s << ", "
                        << c << ", 0], [0, 0, 1]], \"translation_mm\": [" << translation_mm[0] << ", "
                        << translation_mm[1] << ", " << translation_mm[2] << "], \"scale\": " << scale << "}\n";
  }
};

mesh::Mesh moved(mesh::Mesh lung, const Registration& t) {
  for (std::size_t v = 0; v < lung.vertex_count(); ++v) {
    const auto p = t.apply({lung.positions[3 * v], lung.positions[3 * v + 1], lung.positions[3 * v + 2]});
    for (std::size_t i = 0; i < 3; ++i) lung.positions[3 * v + i] = float(p[i]);
  }
  return lung;
}

// The model drawn at model_to_world: the mask is the CPU silhouette of the
// mesh moved by the same transform, and not the unmoved one's.
TEST(ViewerRender, ARegistrationMovesTheSilhouetteAsTheCpuPredicts) {
  TempDir dir;
  const mesh::Mesh lung = small_lung();
  const Registration t;
  t.write(dir / "registration.json");
  const mesh::Mesh world = moved(lung, t);
  const Camera camera = square_camera(look_at_lung(world, 700, deg(15)), 224, 25);
  const ProgramRun r = run_viewer(dir.path(), "-q --mesh builtin:5000 --offscreen --mask --registration '" +
                                                  (dir / "registration.json").string() + "' --out '" +
                                                  dir.path().string() + "'" + camera_flags(camera, 25));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rendered = mask_of(dir / "frame-0000-mono-mask.png");
  EXPECT_GT(covered(rendered), rendered.size() / 10);
  EXPECT_GE(intersection_over_union(rendered, silhouette(world, camera)), 0.98);
  EXPECT_LT(intersection_over_union(rendered, silhouette(lung, camera)), 0.8);
}

// Fiducials in front of the lung (toward the eye) and beside it: each is a
// white marker at its projected pixel, moved by the registration with the
// lung; without --fiducials those pixels are black or the lung's own colour.
TEST(ViewerRender, FiducialsAreMarkersWhereTheCameraProjectsThem) {
  TempDir dir;
  const mesh::Mesh lung = small_lung();
  const mesh::Bounds box = mesh::bounds(lung.positions);
  const double cx = (box.min[0] + box.max[0]) / 2, cz = (box.min[2] + box.max[2]) / 2;
  const std::vector<std::array<double, 3>> fiducials = {
      {cx - 40, box.min[1] - 20, cz + 30}, {cx + 35, box.min[1] - 20, cz - 25}, {box.max[0] + 25, box.min[1], cz}};
  std::ofstream csv(dir / "fiducials.csv");
  csv << "name,x_mm,y_mm,z_mm\n";
  for (std::size_t i = 0; i < fiducials.size(); ++i)
    csv << "f" << i << "," << fiducials[i][0] << "," << fiducials[i][1] << "," << fiducials[i][2] << "\n";
  csv.close();
  const Registration t;
  t.write(dir / "registration.json");
  const Camera camera = square_camera(look_at_lung(moved(lung, t), 600, 0), 256, 25);
  const std::string common = "-q --mesh builtin:5000 --offscreen --colour solid --marker-mm 6 --registration '" +
                             (dir / "registration.json").string() + "'" + camera_flags(camera, 25);
  ASSERT_EQ(run_viewer(dir.path(), common + " --fiducials '" + (dir / "fiducials.csv").string() + "' --out '" +
                                       (dir / "markers").string() + "'")
                .code,
            0);
  ASSERT_EQ(run_viewer(dir.path(), common + " --out '" + (dir / "plain").string() + "'").code, 0);
  const Image with = read_png(dir / "markers" / "frame-0000-mono.png", 4);
  const Image without = read_png(dir / "plain" / "frame-0000-mono.png", 4);
  for (const auto& f : fiducials) {
    const auto at = project(camera, t.apply(f));
    ASSERT_TRUE(at[0] >= 0 && at[0] < 256 && at[1] >= 0 && at[1] < 256) << at[0] << "," << at[1];
    const std::size_t i = std::size_t(at[1]) * 256 + std::size_t(at[0]);
    const std::uint8_t* q = &without.pixels[4 * i];
    EXPECT_TRUE(is_marker(with, at)) << "no marker at " << at[0] << "," << at[1];
    EXPECT_TRUE(q[0] < 10 || int(q[0]) - int(q[1]) > 20) << "a marker without --fiducials";
  }
}

}  // namespace
}  // namespace lungstream::viewer::testing
