// Loading every supported format from files the test writes, the cleaning
// pipeline, and broken input (label "untrusted": these run under ASan/UBSan).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lungstream/mesh/mesh.h"
#include "test_files.h"

namespace lungstream::mesh {
namespace {

using testing::TempDir;
using testing::box;
using testing::expect_refused;
using testing::write_bytes;
namespace fs = std::filesystem;

void expect_box(const Result<LoadedMesh>& loaded, double volume_ml_expected) {
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->mesh.vertex_count(), 8u);
  EXPECT_EQ(loaded->mesh.triangle_count(), 12u);
  EXPECT_TRUE(loaded->report.topology.closed());
  EXPECT_EQ(loaded->report.topology.components, 1u);
  EXPECT_NEAR(volume_ml(loaded->mesh), volume_ml_expected, 1e-4 * volume_ml_expected);
}

TEST(LoadFile, Obj) {
  TempDir dir;
  write_bytes(dir / "box.obj", testing::obj_text(box(100)));
  expect_box(load_file(dir / "box.obj", {}), 1000.0);
}

TEST(LoadFile, StlAsciiIsWelded) {
  TempDir dir;
  write_bytes(dir / "box.stl", testing::stl_ascii(box(100)));
  auto loaded = load_file(dir / "box.stl", {});
  expect_box(loaded, 1000.0);
  // A soup of 36 corners welds to 8 vertices.
  EXPECT_EQ(loaded->report.welded_vertices, 36u - 8u);
}

TEST(LoadFile, StlBinary) {
  TempDir dir;
  write_bytes(dir / "box.stl", testing::stl_binary(box(100)));
  expect_box(load_file(dir / "box.stl", {}), 1000.0);
}

TEST(LoadFile, PlyAscii) {
  TempDir dir;
  write_bytes(dir / "box.ply", testing::ply_ascii(box(100)));
  expect_box(load_file(dir / "box.ply", {}), 1000.0);
}

TEST(LoadFile, GltfInMetres) {
  TempDir dir;
  write_bytes(dir / "box.gltf", testing::gltf_text(box(0.1f)));
  auto loaded = load_file(dir / "box.gltf", {});
  expect_box(loaded, 1000.0);
  EXPECT_EQ(loaded->report.units, Units::m);
  EXPECT_TRUE(loaded->report.units_guessed);
}

TEST(LoadFile, WrittenFormatsReadBackTheSameLung) {
  TempDir dir;
  auto lung = builtin_lung(3'000);
  ASSERT_TRUE(lung.ok());
  for (const char* name : {"lung.obj", "lung.ply", "lung.glb"}) {
    ASSERT_TRUE(write_file(*lung, dir / name).ok()) << name;
    auto back = load_file(dir / name, {});
    ASSERT_TRUE(back.ok()) << name << ": " << back.error().message;
    EXPECT_EQ(back->mesh.vertex_count(), lung->vertex_count()) << name;
    EXPECT_EQ(back->mesh.triangle_count(), lung->triangle_count()) << name;
    // GLB is written in metres, as glTF prescribes, and read back into mm.
    EXPECT_EQ(back->report.units, std::string(name) == "lung.glb" ? Units::m : Units::mm) << name;
    EXPECT_EQ(back->report.topology.components, 2u) << name;
    EXPECT_TRUE(back->report.topology.closed()) << name;
    EXPECT_NEAR(volume_ml(back->mesh), kBuiltinVolumeMl, 1e-4 * kBuiltinVolumeMl) << name;
  }
}

TEST(LoadFile, ExplicitUnitsOverrideTheGuess) {
  TempDir dir;
  write_bytes(dir / "box.obj", testing::obj_text(box(10)));
  auto guessed = load_file(dir / "box.obj", {});
  ASSERT_TRUE(guessed.ok());
  EXPECT_EQ(guessed->report.units, Units::cm);
  EXPECT_NEAR(volume_ml(guessed->mesh), 1000.0, 0.1);
  LoadOptions mm;
  mm.units = Units::mm;
  auto exact = load_file(dir / "box.obj", mm);
  ASSERT_TRUE(exact.ok());
  EXPECT_FALSE(exact->report.units_guessed);
  EXPECT_NEAR(volume_ml(exact->mesh), 1.0, 1e-4);
}

TEST(Units, GuessFromLargestExtent) {
  EXPECT_EQ(guess_units(250.0), Units::mm);
  EXPECT_EQ(guess_units(25.0), Units::cm);
  EXPECT_EQ(guess_units(0.25), Units::m);
  EXPECT_EQ(parse_units("cm").value(), Units::cm);
  EXPECT_EQ(parse_units("auto").value(), Units::automatic);
  EXPECT_FALSE(parse_units("inch").ok());
}

// --- broken input ------------------------------------------------------------

TEST(LoadBroken, EmptyFile) {
  TempDir dir;
  for (const char* name : {"empty.obj", "empty.stl", "empty.ply", "empty.glb"}) {
    write_bytes(dir / name, "");
    expect_refused(load_file(dir / name, {}), Error::Code::parse, dir / name, "empty");
  }
}

TEST(LoadBroken, TruncatedBinaryStl) {
  TempDir dir;
  const std::string whole = testing::stl_binary(box(100));
  write_bytes(dir / "cut.stl", whole.substr(0, whole.size() - 75));
  expect_refused(load_file(dir / "cut.stl", {}), Error::Code::parse, dir / "cut.stl", "truncated");
  write_bytes(dir / "header.stl", whole.substr(0, 40));
  expect_refused(load_file(dir / "header.stl", {}), Error::Code::parse, dir / "header.stl",
                 "truncated");
  // Every prefix is refused cleanly (none is a valid mesh: the box needs all 12).
  for (std::size_t n = 1; n < whole.size(); n += 37) {
    write_bytes(dir / "prefix.stl", whole.substr(0, n));
    EXPECT_FALSE(load_file(dir / "prefix.stl", {}).ok()) << n;
  }
}

TEST(LoadBroken, NanCoordinates) {
  TempDir dir;
  Mesh m = box(100);
  m.positions[4] = std::numeric_limits<float>::quiet_NaN();
  write_bytes(dir / "nan.stl", testing::stl_binary(m));
  expect_refused(load_file(dir / "nan.stl", {}), Error::Code::parse, dir / "nan.stl", "non-finite");
  write_bytes(dir / "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expect_refused(load_file(dir / "nan.obj", {}), Error::Code::parse, dir / "nan.obj", "non-finite");
  m.positions[4] = std::numeric_limits<float>::infinity();
  write_bytes(dir / "inf.stl", testing::stl_binary(m));
  expect_refused(load_file(dir / "inf.stl", {}), Error::Code::parse, dir / "inf.stl", "non-finite");
}

TEST(LoadBroken, IndexOutOfRange) {
  TempDir dir;
  write_bytes(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expect_refused(load_file(dir / "bad.obj", {}), Error::Code::parse, dir / "bad.obj", "range");
  Mesh m = box(100);
  m.indices[5] = 42;
  write_bytes(dir / "bad.ply", testing::ply_ascii(m));
  expect_refused(load_file(dir / "bad.ply", {}), Error::Code::parse, dir / "bad.ply", "range");
  // The cleaning pipeline checks it too, for meshes that do not come from assimp.
  auto r = clean_triangles(m.positions, m.indices, {}, "raw");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("refers to vertex 42"), std::string::npos) << r.error().message;
}

TEST(LoadBroken, OpenSurfaceIsRefusedWhereVolumeIsNeeded) {
  TempDir dir;
  Mesh m = box(100);
  m.indices.resize(m.indices.size() - 6);  // drop one side of the box
  write_bytes(dir / "open.obj", testing::obj_text(m));
  auto relaxed = load_file(dir / "open.obj", {});
  ASSERT_TRUE(relaxed.ok()) << relaxed.error().message;
  EXPECT_FALSE(relaxed->report.topology.closed());
  EXPECT_EQ(relaxed->report.topology.boundary_edges, 4u);
  LoadOptions strict;
  strict.require_closed = true;
  expect_refused(load_file(dir / "open.obj", strict), Error::Code::parse, dir / "open.obj",
                 "open surface");
}

TEST(LoadBroken, ZeroByteAndTruncatedGlb) {
  TempDir dir;
  write_bytes(dir / "zero.glb", "");
  expect_refused(load_file(dir / "zero.glb", {}), Error::Code::parse, dir / "zero.glb", "empty");
  auto lung = builtin_lung(1'000);
  ASSERT_TRUE(lung.ok());
  ASSERT_TRUE(write_file(*lung, dir / "whole.glb").ok());
  std::string whole(fs::file_size(dir / "whole.glb"), '\0');
  std::ifstream(dir / "whole.glb", std::ios::binary).read(whole.data(), std::streamsize(whole.size()));
  for (std::size_t n : {std::size_t{4}, std::size_t{12}, std::size_t{20}, whole.size() / 3,
                        whole.size() - 1}) {
    write_bytes(dir / "cut.glb", whole.substr(0, n));
    expect_refused(load_file(dir / "cut.glb", {}), Error::Code::parse, dir / "cut.glb", "");
  }
}

TEST(LoadBroken, Directory) {
  TempDir dir;
  fs::create_directory(dir / "folder.stl");
  expect_refused(load_file(dir / "folder.stl", {}), Error::Code::io, dir / "folder.stl",
                 "directory");
}

TEST(LoadBroken, MissingFile) {
  TempDir dir;
  expect_refused(load_file(dir / "nothing.obj", {}), Error::Code::io, dir / "nothing.obj",
                 "no such file");
}

TEST(LoadBroken, RandomBytes) {
  TempDir dir;
  unsigned seed = 1;
  for (const char* name : {"r.obj", "r.stl", "r.ply", "r.glb", "r.gltf", "r"}) {
    for (std::size_t size : {std::size_t{1}, std::size_t{100}, std::size_t{4096}}) {
      write_bytes(dir / name, testing::random_bytes(size, seed++));
      expect_refused(load_file(dir / name, {}), Error::Code::parse, dir / name, "");
    }
  }
  // Random bytes after a valid-looking header.
  write_bytes(dir / "h.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\n"
                             "property float x\nproperty float y\nproperty float z\n"
                             "element face 5\nproperty list uchar int vertex_indices\nend_header\n" +
                                 testing::random_bytes(500, 99));
  expect_refused(load_file(dir / "h.ply", {}), Error::Code::parse, dir / "h.ply", "announces 1000000 vertex");
  // The same for ASCII, and a header that would overflow a count times a size.
  write_bytes(dir / "a.ply", "ply\nformat ascii 1.0\nelement vertex 300\nproperty float x\n"
                             "property float y\nproperty float z\nend_header\n0 0 0\n");
  expect_refused(load_file(dir / "a.ply", {}), Error::Code::parse, dir / "a.ply", "announces 300 vertex");
  write_bytes(dir / "o.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\n"
                             "property double x\nend_header\n" + testing::random_bytes(64, 3));
  expect_refused(load_file(dir / "o.ply", {}), Error::Code::parse, dir / "o.ply", "announces");
}

TEST(LoadBroken, SizeLimits) {
  TempDir dir;
  write_bytes(dir / "box.stl", testing::stl_binary(box(100)));
  LoadOptions small_file;
  small_file.max_file_bytes = 100;
  expect_refused(load_file(dir / "box.stl", small_file), Error::Code::parse, dir / "box.stl",
                 "limit");
  LoadOptions few_vertices;
  few_vertices.max_vertices = 10;  // the soup has 36
  expect_refused(load_file(dir / "box.stl", few_vertices), Error::Code::parse, dir / "box.stl",
                 "limit");
}

// --- the cleaning pipeline ---------------------------------------------------

TEST(Clean, DegenerateAndDuplicateTrianglesAreRemoved) {
  Mesh m = box(100);
  m.indices.insert(m.indices.end(), {0, 0, 1, 2, 6, 6});  // degenerate
  m.indices.insert(m.indices.end(), {4, 5, 7, 5, 4, 7});  // a copy, and a copy wound the other way
  auto r = clean_triangles(m.positions, m.indices, {}, "box");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->report.degenerate_removed, 2u);
  EXPECT_EQ(r->report.duplicate_removed, 2u);
  EXPECT_EQ(r->mesh.triangle_count(), 12u);
  EXPECT_TRUE(r->report.topology.closed());
  EXPECT_NEAR(volume_ml(r->mesh), 1000.0, 1e-6);
}

TEST(Clean, WindingIsMadeConsistentAndOutward) {
  Mesh m = box(100);
  std::swap(m.indices[1], m.indices[2]);  // one triangle wound the wrong way
  auto fixed = clean_triangles(m.positions, m.indices, {}, "box");
  ASSERT_TRUE(fixed.ok());
  EXPECT_EQ(fixed->report.triangles_reoriented, 1u);
  EXPECT_EQ(fixed->report.components_flipped, 0u);
  EXPECT_TRUE(fixed->report.topology.oriented());
  EXPECT_NEAR(volume_ml(fixed->mesh), 1000.0, 1e-6);

  Mesh inside_out = box(100);
  for (std::size_t t = 0; t < 12; ++t) std::swap(inside_out.indices[3 * t + 1], inside_out.indices[3 * t + 2]);
  auto flipped = clean_triangles(inside_out.positions, inside_out.indices, {}, "box");
  ASSERT_TRUE(flipped.ok());
  EXPECT_EQ(flipped->report.components_flipped, 1u);
  EXPECT_EQ(flipped->report.triangles_reoriented, 0u);
  EXPECT_NEAR(volume_ml(flipped->mesh), 1000.0, 1e-6);
}

TEST(Clean, SeveralComponentsKeepTheirOwnOrientation) {
  Mesh a = box(100), b = box(50);
  for (std::size_t v = 0; v < b.vertex_count(); ++v) b.positions[3 * v] += 300.0f;
  for (std::size_t t = 0; t < 12; ++t) std::swap(b.indices[3 * t + 1], b.indices[3 * t + 2]);
  for (std::uint32_t i : b.indices) a.indices.push_back(i + 8);
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  auto r = clean_triangles(a.positions, a.indices, {}, "two");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->report.topology.components, 2u);
  EXPECT_EQ(r->report.components_flipped, 1u);
  EXPECT_NEAR(volume_ml(r->mesh), 1000.0 + 125.0, 1e-6);
}

TEST(Clean, NonOrientableSurfaceIsRefused) {
  // A Moebius strip: a band of 5 quads whose ends are joined with a half twist.
  Mesh m;
  const int n = 5;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * 3.14159265358979 * i / n;
    for (int side : {-1, 1}) {
      const double w = 10.0 * side;
      m.positions.push_back(float((100 + w * std::cos(a / 2)) * std::cos(a)));
      m.positions.push_back(float((100 + w * std::cos(a / 2)) * std::sin(a)));
      m.positions.push_back(float(w * std::sin(a / 2)));
    }
  }
  for (std::uint32_t i = 0; i < std::uint32_t(n); ++i) {
    const std::uint32_t a0 = 2 * i, a1 = 2 * i + 1;
    std::uint32_t b0 = 2 * ((i + 1) % n), b1 = b0 + 1;
    if (i + 1 == std::uint32_t(n)) std::swap(b0, b1);  // the half twist
    m.indices.insert(m.indices.end(), {a0, b0, b1, a0, b1, a1});
  }
  auto r = clean_triangles(m.positions, m.indices, {}, "moebius");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("cannot be oriented"), std::string::npos) << r.error().message;
}

TEST(Clean, NothingLeft) {
  auto r = clean_triangles({0, 0, 0, 1, 0, 0}, {0, 0, 1}, {}, "line");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no usable triangles"), std::string::npos);
  EXPECT_FALSE(clean_triangles({0, 0}, {}, {}, "short").ok());
}

}  // namespace
}  // namespace lungstream::mesh
