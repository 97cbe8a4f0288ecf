// The built-in lung: closed, manifold, 2400 ml, the requested resolution, and
// the anatomy the deformation model relies on.
#include <gtest/gtest.h>

#include <cmath>

#include "lungstream/mesh/mesh.h"

namespace lungstream::mesh {
namespace {

void expect_usable_lung(std::size_t requested, double count_tolerance) {
  auto mesh = builtin_lung(requested);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  const double count = double(mesh->vertex_count());
  EXPECT_NEAR(count / double(requested), 1.0, count_tolerance) << count << " vertices";
  const Topology t = analyze(*mesh);
  EXPECT_EQ(t.components, 2u);
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.manifold());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.unreferenced_vertices, 0u);
  // Euler characteristic 2 per sphere: V - E + F = 4 for two lungs, E = 3F/2.
  const auto v = std::int64_t(mesh->vertex_count()), f = std::int64_t(mesh->triangle_count());
  EXPECT_EQ(v - 3 * f / 2 + f, 4);
  EXPECT_NEAR(volume_ml(*mesh), kBuiltinVolumeMl, 0.01 * kBuiltinVolumeMl);
}

TEST(BuiltinLung, TenThousandVertices) { expect_usable_lung(10'000, 0.10); }
TEST(BuiltinLung, HundredThousandVertices) { expect_usable_lung(100'000, 0.10); }
TEST(BuiltinLung, OneMillionVertices) { expect_usable_lung(1'000'000, 0.10); }

TEST(BuiltinLung, CountIsCloseAcrossTheRange) {
  for (std::size_t n : {1'000ul, 1'087ul, 3'333ul, 10'000ul, 10'950ul, 25'000ul, 77'777ul}) {
    auto mesh = builtin_lung(n);
    ASSERT_TRUE(mesh.ok());
    EXPECT_NEAR(double(mesh->vertex_count()) / double(n), 1.0, n >= 10'000 ? 0.02 : 0.06) << n;
    EXPECT_NEAR(volume_ml(*mesh), kBuiltinVolumeMl, 1e-3 * kBuiltinVolumeMl);
  }
}

TEST(BuiltinLung, RefusesCountsOutsideTheRange) {
  EXPECT_FALSE(builtin_lung(999).ok());
  EXPECT_FALSE(builtin_lung(4'000'001).ok());
  EXPECT_EQ(builtin_lung(10).error().code, Error::Code::invalid_argument);
}

TEST(BuiltinLung, HasAdultDimensionsInThePatientFrame) {
  auto mesh = builtin_lung(20'000);
  ASSERT_TRUE(mesh.ok());
  const Bounds b = bounds(mesh->positions);
  const auto e = b.extent();
  EXPECT_GT(e[2], 150.0);  // an adult lung is 150-300 mm tall
  EXPECT_LT(e[2], 300.0);
  EXPECT_GT(e[0], 200.0);  // both lungs side by side, left at +x
  EXPECT_LT(e[0], 350.0);
  // The mediastinum separates the lungs: no vertex near the midline.
  for (std::size_t v = 0; v < mesh->vertex_count(); ++v)
    EXPECT_GT(std::abs(mesh->positions[3 * v]), 15.0) << v;
  // The diaphragmatic base is concave: inside the footprint, at the centre
  // of each lung, the lowest surface point lies above the costophrenic rim.
  for (int side : {-1, 1}) {
    double rim = 1e9, centre_low = 1e9, cx = 0;
    std::size_t n = 0;
    for (std::size_t v = 0; v < mesh->vertex_count(); ++v)
      if (mesh->positions[3 * v] * float(side) > 0) {
        cx += double(mesh->positions[3 * v]);
        ++n;
      }
    cx /= double(n);
    for (std::size_t v = 0; v < mesh->vertex_count(); ++v) {
      const float* p = &mesh->positions[3 * v];
      if (p[0] * float(side) <= 0) continue;
      rim = std::min(rim, double(p[2]));
      if (std::abs(double(p[0]) - cx) < 10 && std::abs(p[1]) < 10) centre_low = std::min(centre_low, double(p[2]));
    }
    EXPECT_GT(centre_low - rim, 20.0) << "side " << side;
  }
}

TEST(BuiltinLung, IsDeterministic) {
  auto a = builtin_lung(5'000), b = builtin_lung(5'000);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->positions, b->positions);
  EXPECT_EQ(a->indices, b->indices);
}

TEST(MeshSource, BuiltinWithAndWithoutCount) {
  auto plain = open_source("builtin", {});
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  EXPECT_NEAR(double(plain->mesh.vertex_count()), double(kBuiltinDefaultVertices),
              0.1 * double(kBuiltinDefaultVertices));
  EXPECT_TRUE(plain->report.topology.closed());
  auto sized = open_source("builtin:5000", {});
  ASSERT_TRUE(sized.ok());
  EXPECT_NEAR(double(sized->mesh.vertex_count()), 5000.0, 300.0);
}

TEST(MeshSource, MalformedBuiltinCounts) {
  for (const char* bad : {"builtin:", "builtin:abc", "builtin:12x", "builtin:-5", "builtin:10"}) {
    auto r = open_source(bad, {});
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().code, Error::Code::invalid_argument) << bad;
    EXPECT_NE(r.error().message.find(bad), std::string::npos) << r.error().message;
  }
  LoadOptions cm;
  cm.units = Units::cm;
  EXPECT_FALSE(open_source("builtin:2000", cm).ok());
}

TEST(MeshSource, AnythingElseIsAPath) {
  auto r = open_source("builtinx", {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Error::Code::io);
}

TEST(VertexGraph, NeighboursAreSymmetricAndUnique) {
  auto mesh = builtin_lung(2'000);
  ASSERT_TRUE(mesh.ok());
  const VertexGraph g = vertex_graph(*mesh);
  ASSERT_EQ(g.offsets.size(), mesh->vertex_count() + 1);
  // A closed triangle mesh has E = 3F/2 undirected edges, each listed twice.
  EXPECT_EQ(g.neighbours.size(), 3 * mesh->triangle_count());
  for (std::uint32_t v = 0; v < mesh->vertex_count(); ++v)
    for (std::uint32_t k = g.offsets[v]; k < g.offsets[v + 1]; ++k) {
      const std::uint32_t w = g.neighbours[k];
      EXPECT_NE(w, v);
      if (k > g.offsets[v]) {
        EXPECT_LT(g.neighbours[k - 1], w);
      }
      EXPECT_TRUE(std::binary_search(g.neighbours.begin() + g.offsets[w],
                                     g.neighbours.begin() + g.offsets[w + 1], v));
    }
}

}  // namespace
}  // namespace lungstream::mesh
