// lungstream-mesh as a user runs it: exit codes, one-line errors, the JSON of
// info, and the files convert and deform write. The built program's path comes
// from CMake (LUNGSTREAM_MESH_PROGRAM).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hostile_files.h"
#include "lungstream/mesh/mesh.h"
#include "test_files.h"

namespace lungstream::mesh {
namespace {

using testing::TempDir;
using testing::write_bytes;
namespace fs = std::filesystem;

struct ProgramRun {
  int code = -1;
  std::string out, err;
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ProgramRun run(const TempDir& dir, const std::string& args) {
  const std::string command = std::string("'") + LUNGSTREAM_MESH_PROGRAM + "' " + args + " > '" +
                              (dir / "stdout").string() + "' 2> '" + (dir / "stderr").string() + "'";
  const int status = std::system(command.c_str());
  ProgramRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(dir / "stdout");
  r.err = read_text(dir / "stderr");
  return r;
}

// Exactly one line on stderr, an error naming `needle`.
void expect_one_line_error(const ProgramRun& r, int code, const std::string& needle) {
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("lungstream-mesh: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST(MeshCli, InfoJsonOfTheBuiltinLung) {
  TempDir dir;
  const ProgramRun r = run(dir, "-q info builtin:2000 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices", "triangles", "components", "closed", "volume_ml", "bbox_mm", "units"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["vertices"].get<double>(), 2000.0, 200.0);
  EXPECT_EQ(j["components"], 2);
  EXPECT_EQ(j["closed"], true);
  EXPECT_NEAR(j["volume_ml"].get<double>(), 2400.0, 24.0);
  EXPECT_EQ(j["units"], "mm");
  EXPECT_GT(j["bbox_mm"]["max"][2].get<double>() - j["bbox_mm"]["min"][2].get<double>(), 150.0);
}

TEST(MeshCli, InfoGuessesUnitsAndReportsOpenSurfaces) {
  TempDir dir;
  write_bytes(dir / "box.stl", testing::stl_binary(testing::box(10)));
  ProgramRun r = run(dir, "info '" + (dir / "box.stl").string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["units"], "cm");
  EXPECT_NEAR(j["volume_ml"].get<double>(), 1000.0, 0.1);
  EXPECT_NE(r.err.find("guessed"), std::string::npos) << r.err;  // the decision is logged

  Mesh open = testing::box(100);
  open.indices.resize(open.indices.size() - 6);
  write_bytes(dir / "open.obj", testing::obj_text(open));
  r = run(dir, "info '" + (dir / "open.obj").string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["closed"], false);
  EXPECT_TRUE(j["volume_ml"].is_null());
  // deform needs the volume: refused.
  r = run(dir, "deform '" + (dir / "open.obj").string() + "' --frames 2 --out '" + (dir / "o").string() + "'");
  expect_one_line_error(r, 2, "open surface");
}

TEST(MeshCli, BrokenFilesGiveOneLineAndTheirExitCode) {
  TempDir dir;
  write_bytes(dir / "empty.stl", "");
  write_bytes(dir / "zero.glb", "");
  const std::string whole = testing::stl_binary(testing::box(100));
  write_bytes(dir / "cut.stl", whole.substr(0, whole.size() / 2));
  write_bytes(dir / "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write_bytes(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  write_bytes(dir / "random.ply", testing::random_bytes(3000, 5));
  fs::create_directory(dir / "folder.obj");
  const std::pair<const char*, int> cases[] = {{"empty.stl", 2}, {"zero.glb", 2},  {"cut.stl", 2},
                                               {"nan.obj", 2},   {"range.obj", 2}, {"random.ply", 2},
                                               {"folder.obj", 1}, {"missing.obj", 1}};
  for (const auto& [name, code] : cases) {
    SCOPED_TRACE(name);
    const std::string path = (dir / name).string();
    expect_one_line_error(run(dir, "info '" + path + "'"), code, path);
    expect_one_line_error(run(dir, "convert '" + path + "' --out '" + (dir / "x.ply").string() + "'"), code, path);
  }
}

// Files that crashed the program or sent it allocating gigabytes: one line,
// exit code 2, whatever their name.
TEST(MeshCli, HostileFilesGiveOneLineNotACrash) {
  TempDir dir;
  const std::string uri = "data:application/octet-stream;base64," +
                          testing::base64(testing::gltf_buffer(testing::box(100)));
  const std::string nested = testing::gltf_text(testing::box(100), uri, testing::chain_of_nodes(100'000));
  write_bytes(dir / "nested.gltf", nested);
  write_bytes(dir / "nested.obj", nested);
  write_bytes(dir / "big", testing::ply_claiming(std::uint64_t{1} << 31));
  write_bytes(dir / "big.stl", testing::ply_claiming(std::uint64_t{1} << 31));
  fs::create_directory(dir / "mesh");
  write_bytes(dir / "secret.bin", testing::gltf_buffer(testing::box(100)));
  write_bytes(dir / "mesh" / "up.gltf", testing::gltf_text(testing::box(100), "../secret.bin"));
  const std::pair<std::string, std::string> cases[] = {
      {"nested.gltf", "deeper than the limit of 256 levels"},
      {"nested.obj", "deeper than the limit of 256 levels"},
      {"big", "more than the limit of 33554432"},
      {"big.stl", "more than the limit of 33554432"},
      {"mesh/up.gltf", "leads outside the mesh's folder"}};
  for (const auto& [name, reason] : cases) {
    SCOPED_TRACE(name);
    const ProgramRun r = run(dir, "info '" + (dir / name).string() + "'");
    expect_one_line_error(r, 2, (dir / name).string());
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
  }
  // The flag lets a trusted file reach outside.
  const ProgramRun allowed =
      run(dir, "-q info '" + (dir / "mesh/up.gltf").string() + "' --allow-outside-references --json");
  ASSERT_EQ(allowed.code, 0) << allowed.err;
  EXPECT_EQ(nlohmann::json::parse(allowed.out)["vertices"], 8);
}

TEST(MeshCli, BadOptionsAreBadInput) {
  TempDir dir;
  expect_one_line_error(run(dir, "info builtin:12"), 2, "builtin:12");
  expect_one_line_error(run(dir, "info builtin:lots"), 2, "builtin:lots");
  expect_one_line_error(run(dir, "convert builtin:2000 --out '" + (dir / "x.txt").string() + "'"), 2, ".txt");
  expect_one_line_error(run(dir, "deform builtin:2000 --frames 0 --out '" + (dir / "d").string() + "'"), 2,
                        "--frames");
  expect_one_line_error(run(dir, "deform builtin:2000 --posture sideways --out '" + (dir / "d").string() + "'"),
                        2, "posture");
  expect_one_line_error(run(dir, "-q deform builtin:2000 --backend vulkan --gpu no-such-gpu --out '" +
                                     (dir / "d").string() + "'"),
                        2, "no Vulkan device matches");
  EXPECT_EQ(run(dir, "info").code, 2);
  EXPECT_EQ(run(dir, "info builtin --units inches").code, 2);
}

TEST(MeshCli, ConvertWritesWhatInfoReadsBack) {
  TempDir dir;
  for (const char* name : {"lung.obj", "lung.ply", "lung.glb"}) {
    const std::string path = (dir / name).string();
    ASSERT_EQ(run(dir, "-q convert builtin:1500 --out '" + path + "'").code, 0) << name;
    const ProgramRun r = run(dir, "-q info '" + path + "' --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["components"], 2) << name;
    EXPECT_NEAR(j["volume_ml"].get<double>(), 2400.0, 24.0) << name;
  }
}

TEST(MeshCli, DeformWritesFramesInOrderAndTheirVolumes) {
  TempDir dir;
  const fs::path out = dir / "breath";
  const ProgramRun r = run(dir, "deform builtin:3000 --frames 12 --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> frames;
  for (const auto& entry : fs::directory_iterator(out))
    if (entry.path().extension() == ".ply") frames.push_back(entry.path().filename().string());
  std::sort(frames.begin(), frames.end());
  ASSERT_EQ(frames.size(), 12u);
  EXPECT_EQ(frames.front(), "frame_0000.ply");
  EXPECT_EQ(frames.back(), "frame_0011.ply");

  std::istringstream csv(read_text(out / "volumes.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "frame,phase,target_ml,mesh_ml");
  int rows = 0;
  double lowest = 1e9, highest = 0;
  while (std::getline(csv, line)) {
    int frame = 0, phase = 0;
    double target = 0, measured = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%lf,%lf", &frame, &phase, &target, &measured), 4) << line;
    EXPECT_EQ(frame, rows);
    EXPECT_NEAR(measured, target, 1e-3 * target) << line;
    lowest = std::min(lowest, measured);
    highest = std::max(highest, measured);
    // The frame on disk has the volume the CSV says.
    if (rows % 5 == 0) {
      auto mesh = load_file(out / frames[std::size_t(rows)], {});
      ASSERT_TRUE(mesh.ok()) << mesh.error().message;
      EXPECT_NEAR(volume_ml(mesh->mesh), measured, 1e-4 * measured);
    }
    ++rows;
  }
  EXPECT_EQ(rows, 12);
  EXPECT_GT(highest - lowest, 400.0);  // a 500 ml tidal breath, sampled at 12 points
}

}  // namespace
}  // namespace lungstream::mesh
