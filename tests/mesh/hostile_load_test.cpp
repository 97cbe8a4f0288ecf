// Hostile mesh files (label "untrusted": these run under ASan/UBSan): content
// decides the format, claimed sizes and depths are refused before assimp
// allocates or recurses, and references stay inside the mesh's folder. Files
// that crashed or exhausted the loader are loaded in a child process.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

#include "hostile_files.h"
#include "lungstream/mesh/mesh.h"
#include "test_files.h"

namespace lungstream::mesh {
namespace {

using testing::box;
using testing::expect_refused;
using testing::expect_refused_in_child;
using testing::TempDir;
using testing::write_bytes;
namespace fs = std::filesystem;

void expect_box(const Result<LoadedMesh>& loaded, const std::string& format) {
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->mesh.vertex_count(), 8u);
  EXPECT_EQ(loaded->mesh.triangle_count(), 12u);
  EXPECT_TRUE(loaded->report.topology.closed());
  EXPECT_EQ(loaded->report.format, format);
}

// --- the content decides the format --------------------------------------------

TEST(ContentSniffing, MisnamedFilesAreReadByTheirContent) {
  TempDir dir;
  for (const char* name : {"ply.stl", "ply.obj", "ply", "ply.mesh"}) {
    write_bytes(dir / name, testing::ply_ascii(box(100)));
    auto loaded = load_file(dir / name, {});
    expect_box(loaded, "PLY");
    EXPECT_TRUE(loaded->report.format_differs_from_name) << name;
  }
  write_bytes(dir / "obj.ply", testing::obj_text(box(100)));
  expect_box(load_file(dir / "obj.ply", {}), "OBJ");
  write_bytes(dir / "stl.glb", testing::stl_binary(box(100)));
  expect_box(load_file(dir / "stl.glb", {}), "binary STL");
  write_bytes(dir / "stl.obj", testing::stl_ascii(box(100)));
  expect_box(load_file(dir / "stl.obj", {}), "ASCII STL");
  write_bytes(dir / "gltf.ply", testing::gltf_text(box(100)));
  expect_box(load_file(dir / "gltf.ply", {}), "glTF");
  write_bytes(dir / "glb.stl", testing::lung_glb(dir));
  auto glb = load_file(dir / "glb.stl", {});
  ASSERT_TRUE(glb.ok()) << glb.error().message;
  EXPECT_EQ(glb->report.format, "GLB");
  EXPECT_EQ(glb->report.topology.components, 2u);
  // A correctly named file says so.
  write_bytes(dir / "box.ply", testing::ply_ascii(box(100)));
  auto named = load_file(dir / "box.ply", {});
  expect_box(named, "PLY");
  EXPECT_FALSE(named->report.format_differs_from_name);
}

TEST(ContentSniffing, UnknownContentIsAClearError) {
  TempDir dir;
  for (const char* name : {"x.obj", "x.ply", "x.gltf", "x"}) {
    write_bytes(dir / name,
                std::string("Kaydara FBX Binary  \0\x1a\0", 23) + testing::random_bytes(200, 7));
    expect_refused(load_file(dir / name, {}), Error::Code::parse, dir / name, "unknown content");
  }
}

// --- claimed sizes, whatever the name ------------------------------------------

TEST(HostilePly, BillionsOfVerticesInATinyFileAreRefusedUnderAnyName) {
  TempDir dir;
  for (const char* name : {"big", "big.obj", "big.stl", "big.mesh", "big.ply"}) {
    write_bytes(dir / name, testing::ply_claiming(std::uint64_t{1} << 31));
    expect_refused_in_child(dir / name,
                            "announces 2147483648 vertex elements, more than the limit");
  }
}

TEST(HostilePly, AHeaderLongerThanTheCheckedPrefixIsRefused) {
  TempDir dir;
  std::string comments;
  while (comments.size() < 70'000)
    comments += "comment padding the header past the checked prefix\n";
  write_bytes(dir / "long", testing::ply_claiming(std::uint64_t{1} << 31, comments));
  expect_refused_in_child(dir / "long", "without end_header in its first 65536 bytes");
}

TEST(HostileGlb, AbsurdChunkLengthsAreRefused) {
  TempDir dir;
  const std::string whole = testing::lung_glb(dir);
  std::string json_chunk = whole;
  testing::put_u32(json_chunk, 12, 0xFFFFFFF0u);
  write_bytes(dir / "json.glb", json_chunk);
  expect_refused_in_child(dir / "json.glb", "JSON chunk claims 4294967280 bytes");
  write_bytes(dir / "json.obj", json_chunk);
  expect_refused_in_child(dir / "json.obj", "JSON chunk claims 4294967280 bytes");

  std::string header = whole;
  testing::put_u32(header, 8, 0xFFFFFFF0u);
  write_bytes(dir / "header.glb", header);
  expect_refused_in_child(dir / "header.glb", "GLB header claims 4294967280 bytes");

  std::uint32_t json_length = 0;
  std::memcpy(&json_length, whole.data() + 12, 4);
  std::string bin = whole;
  testing::put_u32(bin, 20 + json_length, 0xFFFFFFF0u);
  write_bytes(dir / "bin.glb", bin);
  expect_refused_in_child(dir / "bin.glb", "BIN chunk claims 4294967280 bytes");
}

TEST(HostileGltf, ClaimsBeyondTheBufferAreRefused) {
  TempDir dir;
  const std::string good = testing::gltf_text(box(100));
  std::string accessor = good;
  const std::string count = "\"count\":8,";
  accessor.replace(accessor.find(count), count.size(), "\"count\":1073741824,");
  write_bytes(dir / "accessor.gltf", accessor);
  expect_refused_in_child(
      dir / "accessor.gltf",
      "accessors[0] claims 1073741824 elements of 12 bytes, more than its buffer "
      "view's 96 bytes hold");
  std::string buffer = good;
  const std::string length = "\"byteLength\":240,";
  buffer.replace(buffer.find(length), length.size(), "\"byteLength\":4000000000,");
  write_bytes(dir / "buffer.gltf", buffer);
  expect_refused_in_child(dir / "buffer.gltf",
                          "buffers[0] claims 4000000000 bytes, its data holds 240");
}

TEST(HostileGltf, DracoPrimitivesAreRefused) {
  TempDir dir;
  std::string draco = testing::gltf_text(box(100));
  const std::string mode = "\"mode\":4";
  draco.replace(draco.find(mode), mode.size(),
                mode +
                    ",\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":0,"
                    "\"attributes\":{\"POSITION\":0}}}");
  write_bytes(dir / "draco.gltf", draco);
  expect_refused(load_file(dir / "draco.gltf", {}), Error::Code::parse, dir / "draco.gltf",
                 "primitives[0] is Draco-compressed");
}

TEST(HostileText, CountsAreCheckedBeforeAssimpStoresThem) {
  TempDir dir;
  std::string face = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
  for (int k = 0; k < 200; ++k) face += k % 2 ? " 2" : " 1";
  write_bytes(dir / "corners.obj", face + " 3\n");
  LoadOptions few;
  few.max_vertices = 100;
  expect_refused(load_file(dir / "corners.obj", few), Error::Code::parse, dir / "corners.obj",
                 "201 vertices (positions or face corners), more than the limit of 100");
  write_bytes(dir / "box.stl", testing::stl_ascii(box(100)));
  few.max_triangles = 5;
  expect_refused(load_file(dir / "box.stl", few), Error::Code::parse, dir / "box.stl",
                 "12 triangles, more than the limit of 5");
}

// --- depth: refused before assimp recurses --------------------------------------

TEST(HostileGltf, DeeplyNestedNodesGiveTheDepthErrorNotACrash) {
  TempDir dir;
  const std::string nested = testing::gltf_text(
      box(100),
      "data:application/octet-stream;base64," + testing::base64(testing::gltf_buffer(box(100))),
      testing::chain_of_nodes(100'000));
  for (const char* name : {"nested.gltf", "nested.obj", "nested"}) {
    write_bytes(dir / name, nested);
    expect_refused_in_child(dir / name, "node hierarchy is deeper than the limit of 256 levels");
  }
}

TEST(HostileGltf, AHierarchyAtTheDepthLimitStillLoads) {
  TempDir dir;
  const std::string uri =
      "data:application/octet-stream;base64," + testing::base64(testing::gltf_buffer(box(100)));
  write_bytes(dir / "deep.gltf", testing::gltf_text(box(100), uri, testing::chain_of_nodes(256)));
  expect_box(load_file(dir / "deep.gltf", {}), "glTF");
  LoadOptions shallow;
  shallow.max_node_depth = 255;
  expect_refused(load_file(dir / "deep.gltf", shallow), Error::Code::parse, dir / "deep.gltf",
                 "deeper than the limit of 255 levels");
}

TEST(HostileGltf, DeeplyNestedJsonGivesTheNestingErrorNotACrash) {
  TempDir dir;
  std::string gltf = testing::gltf_text(box(100));
  gltf.insert(1, "\"extras\":" + std::string(200'000, '[') + std::string(200'000, ']') + ",");
  write_bytes(dir / "deep.gltf", gltf);
  expect_refused_in_child(dir / "deep.gltf", "JSON is nested deeper than the limit of 64 levels");
}

TEST(HostileGltf, MillionsOfJsonValuesAreRefusedBeforeTheirTreeIsBuilt) {
  TempDir dir;
  std::string gltf = testing::gltf_text(box(100));
  std::string zeros = "[0";
  for (int k = 0; k < 20'000; ++k) zeros += ",0";
  gltf.insert(1, "\"extras\":" + zeros + "],");
  write_bytes(dir / "values.gltf", gltf);
  LoadOptions small;
  small.max_scene_objects = 1'000;  // 16 values each: 16000
  expect_refused(load_file(dir / "values.gltf", small), Error::Code::parse, dir / "values.gltf",
                 "JSON holds more than the limit of 16000 values");
  expect_box(load_file(dir / "values.gltf", {}), "glTF");
}

TEST(HostileGltf, NodesMustFormTrees) {
  TempDir dir;
  const std::string uri =
      "data:application/octet-stream;base64," + testing::base64(testing::gltf_buffer(box(100)));
  write_bytes(
      dir / "cycle.gltf",
      testing::gltf_text(box(100), uri, "[{\"children\":[1],\"mesh\":0},{\"children\":[0]}]"));
  expect_refused_in_child(dir / "cycle.gltf", "glTF nodes form a cycle");
  // Every level listing the next node twice doubles the copies assimp makes.
  write_bytes(dir / "shared.gltf",
              testing::gltf_text(box(100), uri, testing::chain_of_nodes(17, true)));
  expect_refused_in_child(dir / "shared.gltf", "is listed twice as a child of node 0");
  write_bytes(
      dir / "parents.gltf",
      testing::gltf_text(box(100), uri, "[{\"children\":[2]},{\"children\":[2]},{\"mesh\":0}]"));
  expect_refused_in_child(dir / "parents.gltf", "node 2 has two parents (nodes 0 and 1)");
}

// --- references stay in the mesh's folder ---------------------------------------

class References : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "mesh" / "data");
    fs::create_directories(dir_ / "elsewhere");
    const std::string buffer = testing::gltf_buffer(box(100));
    write_bytes(dir_ / "secret.bin", buffer);
    write_bytes(dir_ / "elsewhere" / "secret.bin", buffer);
    write_bytes(dir_ / "mesh" / "box.bin", buffer);
    write_bytes(dir_ / "mesh" / "data" / "box.bin", buffer);
    fs::create_symlink(dir_ / "secret.bin", dir_ / "mesh" / "link.bin");
    fs::create_directory_symlink(dir_ / "elsewhere", dir_ / "mesh" / "linked");
    fs::create_symlink("box.bin", dir_ / "mesh" / "inside-link.bin");
  }
  // A glTF in mesh/ whose buffer is at `uri`.
  fs::path gltf(const std::string& name, const std::string& uri) {
    const fs::path path = dir_ / "mesh" / name;
    write_bytes(path, testing::gltf_text(box(100), uri));
    return path;
  }
  TempDir dir_;
};

TEST_F(References, BuffersOutsideTheFolderAreRefused) {
  const std::pair<const char*, const char*> outside[] = {
      {"up.gltf", "../secret.bin"},
      {"encoded.gltf", "%2E%2E/secret.bin"},
      {"deeper.gltf", "data/../../secret.bin"},
      {"link.gltf", "link.bin"},
      {"linked-folder.gltf", "linked/secret.bin"},
      {"scheme.gltf", "file:///etc/passwd"},
  };
  for (const auto& [name, uri] : outside) {
    SCOPED_TRACE(name);
    const fs::path path = gltf(name, uri);
    const std::string reason =
        std::string(name) == "scheme.gltf" ? "a scheme" : "leads outside the mesh's folder";
    expect_refused(load_file(path, {}), Error::Code::parse, path, reason);
  }
  const fs::path absolute = gltf("absolute.gltf", (dir_ / "secret.bin").string());
  expect_refused(load_file(absolute, {}), Error::Code::parse, absolute, "is an absolute path");
}

TEST_F(References, BuffersInsideTheFolderStillLoad) {
  for (const char* uri : {"box.bin", "data/box.bin", "./data/../box.bin", "inside-link.bin"}) {
    SCOPED_TRACE(uri);
    expect_box(load_file(gltf("inside.gltf", uri), {}), "glTF");
  }
}

TEST_F(References, OutsideReferencesLoadOnlyWhenAllowed) {
  LoadOptions allowed;
  allowed.allow_outside_references = true;
  expect_box(load_file(gltf("up.gltf", "../secret.bin"), allowed), "glTF");
  expect_box(load_file(gltf("link.gltf", "link.bin"), allowed), "glTF");
}

TEST_F(References, ImagesOutsideTheFolderAreRefused) {
  std::string text = testing::gltf_text(box(100), "box.bin");
  text.insert(1, "\"images\":[{\"uri\":\"../../etc/passwd\"}],");
  const fs::path path = dir_ / "mesh" / "image.gltf";
  write_bytes(path, text);
  expect_refused(load_file(path, {}), Error::Code::parse, path,
                 "images[0] uri '../../etc/passwd' leads outside");
}

TEST_F(References, ObjMaterialLibrariesOutsideTheFolderAreNotOpened) {
  write_bytes(dir_ / "evil.mtl", "newmtl evil\nKd 1 0 0\n");
  const fs::path fifo = dir_ / "mesh" / "fifo.mtl";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);  // opening it would block the loader for ever
  for (const char* library : {"../evil.mtl", "fifo.mtl"}) {
    SCOPED_TRACE(library);
    const fs::path path = dir_ / "mesh" / "box.obj";
    write_bytes(path, std::string("mtllib ") + library + "\n" + testing::obj_text(box(100)));
    auto loaded = load_file(path, {});
    expect_box(loaded, "OBJ");
    ASSERT_EQ(loaded->report.references_refused.size(), 1u);
    EXPECT_NE(loaded->report.references_refused[0].find(fs::path(library).filename().string()),
              std::string::npos)
        << loaded->report.references_refused[0];
  }
}

}  // namespace
}  // namespace lungstream::mesh
