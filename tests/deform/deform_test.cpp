// The deformation model: exact volume tracking over a breath, the regional
// pattern of motion, smoothness, and the CPU deformer's contract.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <utility>

#include "lungstream/deform/deform.h"
#include "lungstream/pv/pv.h"

namespace lungstream::deform {
namespace {

using mesh::Mesh;

const Mesh& lung_20k() {
  static const Mesh m = mesh::builtin_lung(20'000).value();
  return m;
}

std::shared_ptr<const DeformationModel> model_of(const Mesh& m, const FieldParameters& p = {}) {
  auto model = build_model(m, p);
  EXPECT_TRUE(model.ok()) << (model.ok() ? "" : model.error().message);
  return std::make_shared<const DeformationModel>(std::move(model).value());
}

const std::shared_ptr<const DeformationModel>& lung_model() {
  static const auto model = model_of(lung_20k());
  return model;
}

// A UV ellipsoid with semi-axes a, b, c around `centre`: one closed component.
Mesh ellipsoid(double a, double b, double c, int rings, int segments) {
  Mesh m;
  auto push = [&m](double x, double y, double z) {
    m.positions.insert(m.positions.end(), {float(x), float(y), float(z)});
  };
  push(0, 0, c);
  for (int r = 1; r < rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      push(a * std::sin(theta) * std::cos(phi), b * std::sin(theta) * std::sin(phi), c * std::cos(theta));
    }
  }
  push(0, 0, -c);
  const auto seg = std::uint32_t(segments);
  auto ring = [seg](int r, std::uint32_t s) { return 1 + std::uint32_t(r - 1) * seg + s % seg; };
  for (std::uint32_t s = 0; s < seg; ++s) m.indices.insert(m.indices.end(), {0, ring(1, s), ring(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r)
    for (std::uint32_t s = 0; s < seg; ++s)
      m.indices.insert(m.indices.end(), {ring(r, s), ring(r + 1, s), ring(r + 1, s + 1), ring(r, s),
                                         ring(r + 1, s + 1), ring(r, s + 1)});
  const auto south = std::uint32_t(m.vertex_count() - 1);
  for (std::uint32_t s = 0; s < seg; ++s)
    m.indices.insert(m.indices.end(), {south, ring(rings - 1, s + 1), ring(rings - 1, s)});
  return m;
}

double measured_ml(std::span<const float> positions, const DeformationModel& model) {
  return mesh::signed_volume_mm3(positions, model.indices) / 1000.0;
}

// Deforms `model` over one breath of the default patient; returns the
// largest relative difference between the mesh's volume and its target.
double worst_tracking_error(const std::shared_ptr<const DeformationModel>& model, int frames) {
  const pv::Patient patient;
  auto timeline = pv::BreathingTimeline::create(patient);
  EXPECT_TRUE(timeline.ok());
  auto deformer = make_cpu_deformer(model, 2, {});
  EXPECT_TRUE(deformer.ok());
  std::vector<float> positions(model->base.size());
  double worst = 0, lowest = 1e9, highest = 0;
  for (int k = 0; k < frames; ++k) {
    const pv::BreathingSample sample = timeline->sample(patient.pattern.period_s() * k / frames);
    auto s = model->scalar_for_breath(sample.volume_ml, patient.pv.frc_ml);
    EXPECT_TRUE(s.ok()) << s.error().message;
    (*deformer)->deform(*s, positions);
    const double target = model->rest_volume_ml * sample.volume_ml / patient.pv.frc_ml;
    const double got = measured_ml(positions, *model);
    worst = std::max(worst, std::abs(got - target) / target);
    lowest = std::min(lowest, got);
    highest = std::max(highest, got);
  }
  // The breath really moved the mesh by the tidal volume, scaled.
  EXPECT_NEAR(highest - lowest, model->rest_volume_ml * patient.pv.tidal_ml / patient.pv.frc_ml,
              0.02 * model->rest_volume_ml * patient.pv.tidal_ml / patient.pv.frc_ml);
  return worst;
}

TEST(VolumePolynomial, IsExactForAnyField) {
  const Mesh& m = lung_20k();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(-2.0f, 2.0f);
  std::vector<float> field(m.positions.size());
  for (float& x : field) x = d(rng);
  const VolumePolynomial v = volume_polynomial(m.positions, field, m.indices);
  for (double s : {-3.0, -0.5, 0.0, 0.7, 4.0}) {
    std::vector<double> moved(m.positions.size());
    double direct = 0;
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
      double p[3][3];
      for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t a = 0; a < 3; ++a) {
          const std::size_t j = 3 * std::size_t(m.indices[t + k]) + a;
          p[k][a] = double(m.positions[j]) + s * double(field[j]);
        }
      direct += p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) +
                p[0][1] * (p[1][2] * p[2][0] - p[1][0] * p[2][2]) +
                p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
    }
    EXPECT_NEAR(v(s), direct / 6, 1e-9 * std::abs(direct / 6)) << s;
  }
}

TEST(Model, TracksTheBreathOnTheBuiltinLung) {
  const double worst = worst_tracking_error(lung_model(), 60);
  EXPECT_LT(worst, 1e-3);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(Model, TracksTheBreathOnALoadedMesh) {
  // The built-in lung shrunk to 1229 ml, moved and written in cm, read back.
  Mesh m = mesh::builtin_lung(8'000).value();
  for (std::size_t j = 0; j < m.positions.size(); ++j)
    m.positions[j] = (m.positions[j] * 0.8f + (j % 3 == 1 ? 40.0f : -15.0f)) / 10.0f;
  const auto dir = std::filesystem::temp_directory_path() / ("lungstream_deform_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(mesh::write_file(m, dir / "small.ply").ok());
  mesh::LoadOptions options;
  options.require_closed = true;
  auto loaded = mesh::load_file(dir / "small.ply", options);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->report.units, mesh::Units::cm);
  const auto model = model_of(loaded->mesh);
  EXPECT_NEAR(model->rest_volume_ml, 2400.0 * 0.512, 2.0);
  EXPECT_LT(worst_tracking_error(model, 40), 1e-3);
}

TEST(Model, TracksTheBreathOnASingleEllipsoid) {
  const Mesh m = ellipsoid(60, 80, 110, 60, 90);
  const auto model = model_of(m);
  EXPECT_FALSE(model->report.mediastinum_found);
  EXPECT_LT(worst_tracking_error(model, 40), 1e-3);
}

TEST(Model, FieldInflatesByOneMillilitrePerUnit) {
  const auto& model = *lung_model();
  EXPECT_NEAR(model.volume.c[1], 1000.0, 1.0);  // dV/ds at rest, mm^3
  EXPECT_NEAR(model.rest_volume_ml, mesh::kBuiltinVolumeMl, 0.01 * mesh::kBuiltinVolumeMl);
  auto s = model.scalar_for_volume(model.rest_volume_ml + 500);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(*s, 500.0, 50.0);  // nearly linear over a tidal breath
  EXPECT_NEAR(model.volume(*s) / 1000.0, model.rest_volume_ml + 500, 1e-6);
  auto below = model.scalar_for_volume(model.rest_volume_ml - 300);
  ASSERT_TRUE(below.ok());
  EXPECT_LT(*below, 0.0);
  EXPECT_EQ(model.scalar_for_volume(model.rest_volume_ml).value(), 0.0);
}

TEST(Model, RefusesVolumesItCannotReach) {
  const auto& model = *lung_model();
  for (double v : {0.0, -5.0, std::nan(""), 1.0, 1e9}) EXPECT_FALSE(model.scalar_for_volume(v).ok()) << v;
  EXPECT_FALSE(model.scalar_for_breath(2500, 0).ok());
}

// Area-free mean |displacement| over the vertices selected by `pick`.
template <typename Pick>
double mean_motion(const DeformationModel& model, Pick pick) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < model.vertex_count(); ++v) {
    if (!pick(v)) continue;
    const auto d = model.displacement(v);
    sum += std::hypot(double(d[0]), double(d[1]), double(d[2]));
    ++count;
  }
  EXPECT_GT(count, 0u);
  return sum / double(count);
}

TEST(Model, TheBaseMovesMoreThanTheApex) {
  const auto& model = *lung_model();
  const mesh::Bounds b = mesh::bounds(model.base);
  const double h = b.max[2] - b.min[2];
  const double base = mean_motion(model, [&](std::size_t v) { return double(model.base[3 * v + 2]) < b.min[2] + 0.15 * h; });
  const double apex = mean_motion(model, [&](std::size_t v) { return double(model.base[3 * v + 2]) > b.max[2] - 0.15 * h; });
  EXPECT_GT(base, 2.0 * apex) << base << " vs " << apex;
}

TEST(Model, TheDiaphragmMovesInferiorlyAsCalibrated) {
  const auto& model = *lung_model();
  EXPECT_TRUE(model.report.calibrated);
  EXPECT_NEAR(model.report.dome_mm_per_litre, model.parameters.diaphragm_mm_per_litre, 0.01 * model.parameters.diaphragm_mm_per_litre);
  EXPECT_GT(model.report.dome_vertices, 100u);
  // Independently: the lowest vertices of each lung move mostly downwards.
  std::vector<float> normals(model.base.size());
  vertex_normals(model.base, model.indices, normals);
  double down = 0, sideways = 0;
  for (std::size_t v = 0; v < model.vertex_count(); ++v)
    if (normals[3 * v + 2] < -0.95f) {
      const auto d = model.displacement(v);
      down -= double(d[2]);
      sideways += std::hypot(double(d[0]), double(d[1]));
    }
  EXPECT_GT(down, 3.0 * sideways);
}

TEST(Model, TheMediastinalSideMovesLittle) {
  const auto& model = *lung_model();
  EXPECT_TRUE(model.report.mediastinum_found);
  std::vector<float> n(model.base.size());
  vertex_normals(model.base, model.indices, n);
  // Facing the midline: normal x against the side's sign; costal: with it.
  auto side = [&](std::size_t v) { return model.base[3 * v] > 0 ? 1.0f : -1.0f; };
  auto level = [&](std::size_t v) { return std::abs(n[3 * v + 2]) < 0.3f; };
  const double medial = mean_motion(model, [&](std::size_t v) { return level(v) && n[3 * v] * side(v) < -0.9f; });
  const double costal = mean_motion(model, [&](std::size_t v) { return level(v) && n[3 * v] * side(v) > 0.9f; });
  EXPECT_LT(medial, 0.5 * costal) << medial << " vs " << costal;
}

TEST(Model, PostureSetsTheGravityAxis) {
  FieldParameters supine;
  supine.posture = Posture::supine;
  supine.diaphragm_mm_per_litre = 0;  // compare the costal pattern alone
  FieldParameters upright = supine;
  upright.posture = Posture::upright;
  const auto lying = model_of(lung_20k(), supine), standing = model_of(lung_20k(), upright);
  std::vector<float> n(lying->base.size());
  vertex_normals(lying->base, lying->indices, n);
  // Supine, the posterior (dependent, +y) wall moves more than the anterior.
  auto ratio = [&](const DeformationModel& m) {
    const double back = mean_motion(m, [&](std::size_t v) { return n[3 * v + 1] > 0.9f; });
    const double front = mean_motion(m, [&](std::size_t v) { return n[3 * v + 1] < -0.9f; });
    return back / front;
  };
  EXPECT_GT(ratio(*lying), 1.05);
  EXPECT_GT(ratio(*lying), ratio(*standing) + 0.03);
  EXPECT_EQ(parse_posture("left-lateral").value(), Posture::left_lateral);
  EXPECT_FALSE(parse_posture("sideways").ok());
  const auto up = up_axis(Posture::supine);
  EXPECT_EQ(up[1], -1.0);  // anterior is up when lying on the back (LPS)
}

TEST(Model, TheFieldIsSmooth) {
  for (std::size_t vertices : {20'000u, 100'000u}) {
    const Mesh m = mesh::builtin_lung(vertices).value();
    const auto model = model_of(m);
    const mesh::VertexGraph g = mesh::vertex_graph(m);
    double worst = 0;
    for (std::size_t v = 0; v < model->vertex_count(); ++v) {
      auto length = [&](std::size_t w) {
        const auto d = model->displacement(w);
        return std::hypot(double(d[0]), double(d[1]), double(d[2]));
      };
      double mean = 0;
      for (std::uint32_t k = g.offsets[v]; k < g.offsets[v + 1]; ++k) mean += length(g.neighbours[k]);
      mean /= double(g.offsets[v + 1] - g.offsets[v]);
      worst = std::max(worst, length(v) / mean);
    }
    EXPECT_LT(worst, 1.5) << vertices << " vertices";
    RecordProperty("worst_neighbour_ratio_" + std::to_string(vertices), std::to_string(worst));
  }
}

TEST(Model, RefusesOpenMeshesAndBadParameters) {
  Mesh open = lung_20k();
  open.indices.resize(open.indices.size() - 3);
  auto r = build_model(open);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("closed"), std::string::npos) << r.error().message;
  FieldParameters bad;
  bad.share = 1.5;
  EXPECT_FALSE(build_model(lung_20k(), bad).ok());
  bad = {};
  bad.pleural_gradient_cmh2o_per_cm = std::nan("");
  EXPECT_FALSE(build_model(lung_20k(), bad).ok());
  EXPECT_FALSE(build_model(Mesh{}).ok());
}

// --- the CPU deformer -------------------------------------------------------

// A model with random rest positions and field, no mesh behind it: enough for
// the arithmetic of deform(), at sizes that take the streaming-store path.
std::shared_ptr<const DeformationModel> random_model(std::size_t vertices, unsigned seed) {
  DeformationModel m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-150.0f, 150.0f);
  std::uniform_int_distribution<int> step(-32767, 32767);
  m.base.resize(3 * vertices);
  m.field.resize(3 * vertices);
  for (float& x : m.base) x = pos(rng);
  for (std::int16_t& q : m.field) q = std::int16_t(step(rng));
  m.field_scale = 1e-4f;
  for (std::uint32_t t = 0; t + 2 < vertices; t += 3) m.indices.insert(m.indices.end(), {t, t + 1, t + 2});
  return std::make_shared<const DeformationModel>(std::move(m));
}

TEST(CpuDeformer, IsBaseplusSTimesFieldForAnyThreadCountAndAlignment) {
  for (std::size_t vertices : {std::size_t{37}, std::size_t{5'003}, std::size_t{800'001}}) {
    const auto model = random_model(vertices, unsigned(vertices));
    const double s = 123.25;
    const auto factor = float(s * double(model->field_scale));
    std::vector<float> expected(model->base.size());
    for (std::size_t j = 0; j < expected.size(); ++j)
      expected[j] = model->base[j] + factor * float(model->field[j]);
    for (unsigned threads : {1u, 2u, 3u}) {
      auto deformer = make_cpu_deformer(model, threads, {});
      ASSERT_TRUE(deformer.ok());
      EXPECT_EQ((*deformer)->threads(), threads);
      // One float past an aligned start, so the output is misaligned too.
      std::vector<float> storage(expected.size() + 1, -1.0f);
      for (std::size_t shift : {0u, 1u}) {
        std::span<float> out(storage.data() + shift, expected.size());
        (*deformer)->deform(s, out);
        EXPECT_TRUE(std::equal(out.begin(), out.end(), expected.begin()))
            << vertices << " vertices, " << threads << " threads, shift " << shift;
      }
    }
  }
}

TEST(CpuDeformer, NormalsMatchTheReferenceAndPointOutward) {
  const auto& model = lung_model();
  auto deformer = make_cpu_deformer(model, 2, {});
  ASSERT_TRUE(deformer.ok());
  std::vector<float> positions(model->base.size()), normals(model->base.size()), reference(model->base.size());
  (*deformer)->deform(400.0, positions);
  (*deformer)->normals(positions, normals);
  vertex_normals(positions, model->indices, reference);
  EXPECT_EQ(normals, reference);
  // Outward: along the displacement of an inflating lung for nearly all vertices.
  std::size_t outward = 0;
  for (std::size_t v = 0; v < model->vertex_count(); ++v) {
    const float* n = &normals[3 * v];
    EXPECT_NEAR(std::hypot(n[0], n[1], n[2]), 1.0f, 1e-5f);
    const auto d = model->displacement(v);
    outward += n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0;
  }
  EXPECT_GT(double(outward), 0.98 * double(model->vertex_count()));
}

TEST(CpuDeformer, WrongBufferSizesThrow) {
  auto deformer = make_cpu_deformer(lung_model(), 1, {});
  ASSERT_TRUE(deformer.ok());
  std::vector<float> small(10), right(lung_model()->base.size());
  EXPECT_THROW((*deformer)->deform(1.0, small), std::invalid_argument);
  EXPECT_THROW((*deformer)->normals(right, small), std::invalid_argument);
}

TEST(CpuDeformer, ThePipelinedFormGivesThePositionsAndTheCodecsIntegers) {
  const auto model = random_model(5'003, 11);
  const codec::Grid grid{{-1.25, 2.5, 0.75}, 0.05};
  auto deformer = make_cpu_deformer(model, 3, grid);
  ASSERT_TRUE(deformer.ok()) << deformer.error().message;
  EXPECT_EQ((*deformer)->grid().step_mm, 0.05);
  std::vector<float> expected(model->base.size());
  std::vector<std::int32_t> integers(model->base.size());
  // Two frames in flight, each waited for after the other was submitted.
  auto first = (*deformer)->submit(-40.5);
  auto second = (*deformer)->submit(123.25);
  ASSERT_TRUE(first.ok() && second.ok());
  for (const auto& [ticket, s] : {std::pair{*second, 123.25}, std::pair{*first, -40.5}}) {
    auto frame = (*deformer)->wait(ticket);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    (*deformer)->deform(s, expected);
    ASSERT_TRUE(codec::quantize(grid, expected, integers).ok());
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), frame->positions.begin())) << s;
    EXPECT_TRUE(std::equal(integers.begin(), integers.end(), frame->quantized.begin())) << s;
  }
  // A third submit reuses the first one's buffers: its ticket has expired.
  ASSERT_TRUE((*deformer)->submit(1.0).ok());
  EXPECT_FALSE((*deformer)->wait(*first).ok());
  EXPECT_TRUE((*deformer)->wait(*second).ok());
  EXPECT_FALSE((*deformer)->wait(0).ok());
  EXPECT_FALSE((*deformer)->wait(99).ok());
}

// Runs the CPU deformers made in its scope on one kernel (LUNGSTREAM_CPU_KERNEL).
class ForcedKernel {
 public:
  explicit ForcedKernel(const char* name) { setenv("LUNGSTREAM_CPU_KERNEL", name, 1); }
  ~ForcedKernel() { unsetenv("LUNGSTREAM_CPU_KERNEL"); }
  ForcedKernel(const ForcedKernel&) = delete;
  ForcedKernel& operator=(const ForcedKernel&) = delete;
};

// Every kernel this machine can run.
std::vector<const char*> runnable_kernels() {
  std::vector<const char*> kernels{"portable"};
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) kernels.push_back("avx2");
  if (__builtin_cpu_supports("avx512f")) kernels.push_back("avx512");
#endif
  return kernels;
}

// The pipeline the fused kernels replace: base + factor * field in float, then
// codec::quantize. Frames of every kernel must equal it bit for bit.
void expect_reference_bits(const std::shared_ptr<const DeformationModel>& model, const codec::Grid& grid,
                           double s, const std::string& what) {
  const auto factor = float(s * double(model->field_scale));
  std::vector<float> expected(model->base.size());
  for (std::size_t j = 0; j < expected.size(); ++j) expected[j] = model->base[j] + factor * float(model->field[j]);
  std::vector<std::int32_t> integers(expected.size());
  ASSERT_TRUE(codec::quantize(grid, expected, integers).ok());
  for (unsigned threads : {1u, 2u}) {
    auto deformer = make_cpu_deformer(model, threads, grid);
    ASSERT_TRUE(deformer.ok()) << deformer.error().message;
    auto ticket = (*deformer)->submit(s);
    ASSERT_TRUE(ticket.ok());
    auto frame = (*deformer)->wait(*ticket);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    ASSERT_EQ(frame->positions.size(), expected.size());
    EXPECT_EQ(std::memcmp(frame->positions.data(), expected.data(), expected.size() * sizeof(float)), 0)
        << what << ", " << threads << " threads: positions";
    EXPECT_TRUE(std::equal(integers.begin(), integers.end(), frame->quantized.begin()))
        << what << ", " << threads << " threads: integers";
  }
}

TEST(CpuDeformer, EveryFusedKernelGivesTheReferencePipelinesBits) {
  const codec::Grid grid{{-1.25, 2.5, 0.75}, 0.05};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> scalar(50.0, 900.0);
  for (const char* kernel : runnable_kernels()) {
    ForcedKernel forced(kernel);
    for (std::size_t vertices : std::initializer_list<std::size_t>{1, 7, 8, 9, 4095, 4096, 4097, 100'000, 1'000'000}) {
      const double s = std::uniform_int_distribution<int>(0, 1)(rng) ? scalar(rng) : -scalar(rng);
      expect_reference_bits(random_model(vertices, unsigned(vertices) + 3), grid, s,
                            std::string(kernel) + ", " + std::to_string(vertices) + " vertices, s " +
                                std::to_string(s));
    }
  }
}

// A grid so fine that grid coordinates pass 2^26 (up to 3e8 here, within
// int32), where no kernel may take its fast path: each gives the reference's
// integers.
TEST(CpuDeformer, EveryFusedKernelGivesTheReferenceBitsOnAGridTooFineForItsFastPath) {
  const auto model = random_model(8192, 29);
  for (const char* kernel : runnable_kernels()) {
    ForcedKernel forced(kernel);
    expect_reference_bits(model, {{0.5, -0.25, 1.0}, 1e-5}, 431.5, std::string(kernel) + ", step 1e-5 mm");
  }
}

// Positions exactly half a step between grid points (one value in 256 here):
// the fast rounding must hand them to the exact one, which rounds away from zero.
TEST(CpuDeformer, EveryFusedKernelRoundsExactHalfStepsAwayFromZero) {
  const codec::Grid grid{{0.0, 0.0, 0.0}, 0.25};
  DeformationModel ties = *random_model(4097, 5);
  for (float& x : ties.base) x = std::round(x * 8.0f) / 8.0f;
  ties.field_scale = 1.0f / 1024.0f;  // base + 3 * field / 1024 is exact in float
  const auto model = std::make_shared<const DeformationModel>(std::move(ties));
  for (const char* kernel : runnable_kernels()) {
    ForcedKernel forced(kernel);
    expect_reference_bits(model, grid, 3.0, std::string(kernel) + ", half steps");
  }
}

TEST(CpuDeformer, AnUnknownForcedKernelIsRefused) {
  ForcedKernel forced("sse9");
  auto deformer = make_cpu_deformer(random_model(7, 1), 1, {});
  ASSERT_FALSE(deformer.ok());
  EXPECT_NE(deformer.error().message.find("LUNGSTREAM_CPU_KERNEL"), std::string::npos);
}

// Grid coordinates near -1e10, and near 1e16 (whole numbers in double, so no
// rounding check sends them to the exact path) on 8192 vertices (no tail left
// to a kernel's scalar code).
TEST(CpuDeformer, APositionOffTheInt32GridIsAnErrorNotAWrongInteger) {
  const std::pair<std::shared_ptr<const DeformationModel>, codec::Grid> cases[] = {
      {lung_model(), {{1e4, 1e4, 1e4}, 1e-6}}, {random_model(8192, 29), {{1e10, 1e10, 1e10}, 1e-6}}};
  for (const char* kernel : runnable_kernels()) {
    ForcedKernel forced(kernel);
    for (const auto& [model, grid] : cases) {
      auto deformer = make_cpu_deformer(model, 2, grid);
      ASSERT_TRUE(deformer.ok());
      auto ticket = (*deformer)->submit(431.5);
      ASSERT_TRUE(ticket.ok());
      auto frame = (*deformer)->wait(*ticket);
      ASSERT_FALSE(frame.ok()) << kernel << ", origin " << grid.origin_mm[0];
      EXPECT_EQ(frame.error().code, Error::Code::invalid_argument) << kernel;
    }
  }
}

TEST(CpuDeformer, RefusesWhatItCannotRun) {
  EXPECT_FALSE(make_cpu_deformer(nullptr, 1, {}).ok());
  EXPECT_FALSE(make_cpu_deformer(lung_model(), 2000, {}).ok());
  EXPECT_FALSE(make_cpu_deformer(lung_model(), 1, {{0.0, 0.0, 0.0}, -1.0}).ok());
  EXPECT_EQ(parse_backend("auto").value(), Backend::automatic);
  EXPECT_FALSE(parse_backend("gpu").ok());
}

}  // namespace
}  // namespace lungstream::deform
