// lungstream-register as a user runs it: the JSON of both commands end to
// end on real files, and one-line errors with their exit codes for bad ones.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "lungstream/mesh/landmarks.h"
#include "lungstream/mesh/mesh.h"
#include "lungstream/sdk/registration.h"
#include "test_files.h"

namespace lungstream::sdk {
namespace {

using mesh::testing::TempDir;
using mesh::testing::write_bytes;

struct ProgramRun {
  int code = -1;
  std::string out, err;
};

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ProgramRun run(const TempDir& dir, const std::string& args) {
  const std::string command = std::string("'") + LUNGSTREAM_REGISTER_PROGRAM + "' " + args + " > '" +
                              (dir / "stdout").string() + "' 2> '" + (dir / "stderr").string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(dir / "stdout"), read_text(dir / "stderr")};
}

void expect_one_line_error(const ProgramRun& r, int code, const std::string& needle) {
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("lungstream-register: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

RigidTransform truth() {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.1, 0.9, 0.4).normalized()).toRotationMatrix();
  RigidTransform t;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      t.rotation[i][j] = r(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  t.translation_mm = {-300.0, 150.0, 1100.0};
  return t;
}

// The built-in lung's landmarks as a model file, and as measured in the world
// (through truth(), each moved by `offset_mm` along x).
void write_fiducials(const TempDir& dir, const std::vector<double>& offset_mm) {
  const auto lung = mesh::builtin_lung(20'000);
  ASSERT_TRUE(lung);
  std::string model = "name,x_mm,y_mm,z_mm\n", world = "name,x_mm,y_mm,z_mm\n";
  const auto landmarks = mesh::lung_landmarks(lung->positions);
  ASSERT_EQ(landmarks.size(), 10u);
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const auto& p = landmarks[i].position_mm;
    model += fmt::format("{},{:.17g},{:.17g},{:.17g}\n", landmarks[i].name, p[0], p[1], p[2]);
    Point3 w = truth().apply(p);
    w[0] += offset_mm[i];
    world += fmt::format("{},{:.17g},{:.17g},{:.17g}\n", landmarks[i].name, w[0], w[1], w[2]);
  }
  write_bytes(dir / "model.csv", model);
  write_bytes(dir / "world.csv", world);
}

const std::vector<double> kSmallOffsets = {0.3, -0.2, 0.1, 0.4, -0.3, 0.2, -0.1, 0.0, 0.25, -0.35};

TEST(RegisterCli, FiducialsJsonEndToEnd) {
  TempDir dir;
  write_fiducials(dir, kSmallOffsets);
  const ProgramRun r = run(dir, "-q fiducials --model " + (dir / "model.csv").string() + " --measured " +
                                    (dir / "world.csv").string() + " --target 0,0,0 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"rotation", "translation_mm", "scale", "fre_mm", "residuals_mm", "predicted_tre_mm",
                          "fiducials_used", "outliers"})
    EXPECT_TRUE(j.contains(key)) << key;
  const RigidTransform t = truth();
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(j["rotation"][i][k].get<double>(), t.rotation[i][k], 0.01);
    EXPECT_NEAR(j["translation_mm"][i].get<double>(), t.translation_mm[i], 2.0);
  }
  EXPECT_EQ(j["scale"], 1.0);
  EXPECT_EQ(j["fiducials_used"], 10);
  EXPECT_EQ(j["residuals_mm"].size(), 10u);
  EXPECT_TRUE(j["residuals_mm"].contains("apex_left"));
  EXPECT_TRUE(j["outliers"].empty());
  EXPECT_GT(j["fre_mm"].get<double>(), 0.05);
  EXPECT_LT(j["fre_mm"].get<double>(), 0.5);
  EXPECT_EQ(j["target_mm"], nlohmann::json::array({0.0, 0.0, 0.0}));
  EXPECT_GT(j["predicted_tre_mm"].get<double>(), 0.0);
}

TEST(RegisterCli, FiducialsFlagsAnOutlierAndTakesTheTrackersFle) {
  TempDir dir;
  auto offsets = kSmallOffsets;
  offsets[3] = 25.0;  // anterior_left bumped
  write_fiducials(dir, offsets);
  const ProgramRun r = run(dir, "fiducials --model " + (dir / "model.csv").string() + " --measured " +
                                    (dir / "world.csv").string() + " --fle-mm 0.5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outliers"], nlohmann::json::array({"anterior_left"}));
  EXPECT_EQ(j["fle_rms_mm"], 0.5);
  EXPECT_EQ(j["fle_estimated"], false);
  EXPECT_NE(r.err.find("'anterior_left' is an outlier"), std::string::npos) << r.err;
}

TEST(RegisterCli, FiducialsRefusesBadFilesInOneLine) {
  TempDir dir;
  write_fiducials(dir, kSmallOffsets);
  write_bytes(dir / "renamed.csv", "name,x_mm,y_mm,z_mm\napex_left,1,2,3\nnavel,4,5,6\nbase_left,7,8,1\n");
  const std::string model = " --model " + (dir / "model.csv").string();
  expect_one_line_error(run(dir, "fiducials" + model + " --measured " + (dir / "renamed.csv").string()), 2,
                        "'navel' is not among the model's 10");
  expect_one_line_error(run(dir, "fiducials" + model + " --measured " + (dir / "none.csv").string()), 1,
                        "none.csv: cannot read");
  write_bytes(dir / "bad.csv", "name,x_mm,y_mm,z_mm\napex_left,1,x,3\n");
  expect_one_line_error(run(dir, "fiducials" + model + " --measured " + (dir / "bad.csv").string()), 2,
                        "bad.csv:2: 'x' is not a finite number");
  expect_one_line_error(run(dir, "fiducials" + model + " --measured " + (dir / "world.csv").string() +
                                     " --target 1,2"),
                        2, "--target '1,2'");
}

// A cloud of the lung's anterior vertices in the world, as CSV or binary PLY.
std::vector<Point3> anterior_points(const mesh::Mesh& lung) {
  std::vector<Point3> points;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (std::size_t v = 0; v < lung.vertex_count(); v += 2) {
    const Point3 p{lung.positions[3 * v], lung.positions[3 * v + 1], lung.positions[3 * v + 2]};
    if (p[1] > 0.0) continue;  // the camera looks at the front
    Point3 w = truth().apply(p);
    for (double& c : w) c += noise(rng);
    points.push_back(w);
  }
  return points;
}

void write_ply(const std::filesystem::path& path, const std::vector<Point3>& points) {
  std::string bytes = fmt::format(
      "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar intensity\nend_header\n",
      points.size());
  for (const Point3& p : points) {
    for (const double c : p) {
      const auto f = static_cast<float>(c);
      bytes.append(reinterpret_cast<const char*>(&f), sizeof f);
    }
    bytes.push_back('\x7f');
  }
  write_bytes(path, bytes);
}

TEST(RegisterCli, SurfaceRefinesTheFiducialRegistrationEndToEnd) {
  TempDir dir;
  auto offsets = kSmallOffsets;
  for (double& o : offsets) o *= 8.0;  // a rough fiducial registration, a few mm off
  write_fiducials(dir, offsets);
  const ProgramRun init = run(dir, "-q fiducials --model " + (dir / "model.csv").string() + " --measured " +
                                       (dir / "world.csv").string() + " --json");
  ASSERT_EQ(init.code, 0) << init.err;
  write_bytes(dir / "init.json", init.out);
  const auto lung = mesh::builtin_lung(20'000);
  ASSERT_TRUE(lung);
  const std::vector<Point3> points = anterior_points(*lung);
  std::string csv = "x_mm,y_mm,z_mm\n";
  for (const Point3& p : points) csv += fmt::format("{:.9g},{:.9g},{:.9g}\n", p[0], p[1], p[2]);
  write_bytes(dir / "cloud.csv", csv);
  write_ply(dir / "cloud.ply", points);

  for (const char* cloud : {"cloud.csv", "cloud.ply"}) {
    const ProgramRun r = run(dir, "-q surface --mesh builtin:20000 --points " + (dir / cloud).string() +
                                      " --init " + (dir / "init.json").string() + " --json");
    ASSERT_EQ(r.code, 0) << cloud << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"rotation", "translation_mm", "rms_mm", "inlier_fraction", "iterations", "converged"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["converged"], true);
    EXPECT_LT(j["rms_mm"].get<double>(), 1.0);
    RigidTransform fit;
    for (std::size_t i = 0; i < 3; ++i) {
      for (std::size_t k = 0; k < 3; ++k) fit.rotation[i][k] = j["rotation"][i][k].get<double>();
      fit.translation_mm[i] = j["translation_mm"][i].get<double>();
    }
    EXPECT_LT(fit.inverse().compose(truth()).rotation_angle_deg(), 0.5) << cloud;
    const Point3 a = fit.apply({0, 0, 0}), b = truth().apply({0, 0, 0});
    EXPECT_LT(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]), 1.0) << cloud;
  }
}

TEST(RegisterCli, SurfaceRefusesBadCloudsAndInitsInOneLine) {
  TempDir dir;
  write_bytes(dir / "short.ply",
              "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\n"
              "property float z\nend_header\n0123456789ab");
  expect_one_line_error(run(dir, "surface --mesh builtin:2000 --points " + (dir / "short.ply").string()), 2,
                        "1000 vertices claimed, the file holds 1");
  write_bytes(dir / "noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                               "end_header\n1 2\n");
  expect_one_line_error(run(dir, "surface --mesh builtin:2000 --points " + (dir / "noz.ply").string()), 2,
                        "has no z");
  write_bytes(dir / "cloud.csv", "x_mm,y_mm,z_mm\n1,2,inf\n");
  expect_one_line_error(run(dir, "surface --mesh builtin:2000 --points " + (dir / "cloud.csv").string()), 2,
                        "cloud.csv:2: not a finite number");
  write_bytes(dir / "ok.csv", "x_mm,y_mm,z_mm\n1,2,3\n");
  write_bytes(dir / "init.json", R"({"rotation": [[1,0,0],[0,1,0]], "translation_mm": [0,0,0]})");
  expect_one_line_error(run(dir, "surface --mesh builtin:2000 --points " + (dir / "ok.csv").string() +
                                     " --init " + (dir / "init.json").string()),
                        2, "init.json: needs rotation");
  write_bytes(dir / "mirror.json", R"({"rotation": [[-1,0,0],[0,1,0],[0,0,1]], "translation_mm": [0,0,0]})");
  expect_one_line_error(run(dir, "surface --mesh builtin:2000 --points " + (dir / "ok.csv").string() +
                                     " --init " + (dir / "mirror.json").string()),
                        2, "not a proper rotation");
  expect_one_line_error(run(dir, "surface --mesh builtin:2000 --points " + (dir / "ok.csv").string()), 2,
                        "at least 6 points");
}

}  // namespace
}  // namespace lungstream::sdk
