// sample()'s engine on synthetic frames, no DDS: which frames a stream time
// falls between, interpolation, extrapolation by at most one interval, hold,
// generations never mixed, the playout delay's rule, late frames, the output
// conventions and their winding, normals against a reference, and buffers
// that are too small.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "frame_normals.h"
#include "normals.h"
#include "playout_delay.h"
#include "presenter.h"
#include "vertex_convention.h"
#include "vertex_transform.h"

namespace lungstream::sdk {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kInterval = 16 * kMs;

// A tetrahedron-free single-vertex-per-frame stream is too thin: each frame
// carries two vertices whose x is the frame's time in ms and y = 2x.
std::shared_ptr<const Frame> frame_at(std::uint64_t seq, std::int64_t depicts_ns,
                                      std::uint64_t generation = 1) {
  auto f = std::make_shared<Frame>();
  f->seq = seq;
  f->generation = generation;
  f->depicts_time_ns = depicts_ns;
  f->volume_ml = static_cast<double>(depicts_ns) / kMs;
  const float x = static_cast<float>(depicts_ns / kMs);
  f->positions_mm = {x, 2 * x, 0, -x, 0, 1};
  return f;
}

// The stream's vertices in a convention, without a registration.
void convert(const float* lps, std::size_t vertices, VertexConvention c, float* out) {
  blend_transform(lps, nullptr, 0, vertices, output_transform(c, nullptr), out);
}

struct Sampled {
  SampleResult result;
  std::vector<float> positions;
};

Sampled sample_at(Presenter& p, std::int64_t display_ns) {
  Sampled s;
  s.positions.resize(6);
  SampleTarget target;
  target.positions = s.positions.data();
  target.position_capacity = s.positions.size();
  Result<SampleResult> r = p.sample(display_ns, target);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  if (r) s.result = *r;
  return s;
}

PresentationOptions fixed_delay(double ms) {
  PresentationOptions o;
  o.target_delay_ms = ms;
  return o;
}

TEST(Presenter, InterpolatesBetweenTheFramesAroundTheStreamTime) {
  Presenter p(fixed_delay(50));
  for (std::uint64_t k = 0; k < 4; ++k) p.add(frame_at(k + 1, 1000 * kMs + std::int64_t(k) * kInterval), 0);
  // Display 1070 ms - 50 ms delay = stream time 1020 ms: between 1016 and 1032.
  const Sampled s = sample_at(p, 1070 * kMs);
  EXPECT_EQ(s.result.mode, SampleMode::interpolated);
  EXPECT_EQ(s.result.stream_time_ns, 1020 * kMs);
  EXPECT_EQ(s.result.delay_ns, 50 * kMs);
  EXPECT_EQ(s.result.seq_before, 2u);
  EXPECT_EQ(s.result.seq_after, 3u);
  EXPECT_DOUBLE_EQ(s.result.fraction, 0.25);
  EXPECT_EQ(s.result.frames_behind, 2u);
  EXPECT_NEAR(s.positions[0], 1020.0f, 1e-3f);
  EXPECT_NEAR(s.positions[1], 2040.0f, 1e-3f);
  EXPECT_NEAR(s.result.volume_ml, 1020.0, 1e-9);
}

TEST(Presenter, ExtrapolatesAtMostOneIntervalThenHolds) {
  Presenter p(fixed_delay(10));
  p.add(frame_at(1, 1000 * kMs), 0);
  p.add(frame_at(2, 1016 * kMs), 0);
  const Sampled ahead = sample_at(p, (1016 + 8 + 10) * kMs);
  EXPECT_EQ(ahead.result.mode, SampleMode::extrapolated);
  EXPECT_EQ(ahead.result.extrapolated_ns, 8 * kMs);
  EXPECT_DOUBLE_EQ(ahead.result.fraction, 1.5);
  EXPECT_NEAR(ahead.positions[0], 1024.0f, 1e-3f);
  EXPECT_EQ(ahead.result.frames_behind, 0u);
  const Sampled far = sample_at(p, (1016 + 17 + 10) * kMs);
  EXPECT_EQ(far.result.mode, SampleMode::held);
  EXPECT_EQ(far.result.stream_time_ns, 1016 * kMs);
  EXPECT_EQ(far.result.seq_before, 2u);
  EXPECT_NEAR(far.positions[0], 1016.0f, 1e-3f);
  const PresentationStats st = p.stats();
  EXPECT_EQ(st.extrapolated, 1u);
  EXPECT_EQ(st.held, 1u);
  EXPECT_EQ(st.extrapolated_ns, 8 * kMs);
}

TEST(Presenter, HoldsASingleFrameAndTheOldestBeforeIt) {
  Presenter p(fixed_delay(10));
  p.add(frame_at(7, 1000 * kMs), 0);
  EXPECT_EQ(sample_at(p, 1020 * kMs).result.mode, SampleMode::held);
  const Sampled before = sample_at(p, 900 * kMs);
  EXPECT_EQ(before.result.mode, SampleMode::held);
  EXPECT_EQ(before.result.seq_before, 7u);
  EXPECT_EQ(before.result.frames_behind, 1u);
}

TEST(Presenter, NeverMixesGenerations) {
  Presenter p(fixed_delay(10));
  p.add(frame_at(1, 1000 * kMs, 1), 0);
  p.add(frame_at(2, 1016 * kMs, 1), 0);
  p.add(frame_at(1, 1020 * kMs, 2), 0);  // a restart: its frame replaces the history
  const Sampled s = sample_at(p, 1018 * kMs);
  EXPECT_EQ(s.result.mode, SampleMode::held);
  EXPECT_EQ(s.result.seq_before, 1u);
  EXPECT_EQ(s.result.stream_time_ns, 1020 * kMs);
  EXPECT_NEAR(s.positions[0], 1020.0f, 1e-3f);
}

TEST(Presenter, KeepsABoundedHistory) {
  Presenter p(fixed_delay(1000));
  for (std::uint64_t k = 0; k < 20; ++k) p.add(frame_at(k + 1, 1000 * kMs + std::int64_t(k) * kInterval), 0);
  // Far in the past: the oldest kept is frame 20 - capacity + 1.
  const Sampled s = sample_at(p, 1000 * kMs);
  EXPECT_EQ(s.result.mode, SampleMode::held);
  EXPECT_EQ(s.result.seq_before, 20 - FrameHistory::kDefaultCapacity + 1);
  EXPECT_EQ(s.result.frames_behind, FrameHistory::kDefaultCapacity);
}

TEST(Presenter, CountsAFrameThatCameAfterTheDisplayThatNeededIt) {
  Presenter p(fixed_delay(10));
  p.add(frame_at(1, 1000 * kMs), 0);
  p.add(frame_at(2, 1016 * kMs), 0);
  sample_at(p, 1020 * kMs);  // stream time 1010: frame 2 was there in time
  p.add(frame_at(3, 1032 * kMs), 0);
  EXPECT_EQ(p.stats().late_frames, 0u);
  sample_at(p, 1050 * kMs);  // stream time 1040: wants frame 4, not there yet
  p.add(frame_at(4, 1048 * kMs), 0);
  EXPECT_EQ(p.stats().late_frames, 1u);
}

TEST(Presenter, RefusesNullAndSmallBuffersAndWritesNothing) {
  Presenter p(fixed_delay(10));
  std::vector<float> out(6, -7.0f);
  SampleTarget target;
  target.positions = out.data();
  target.position_capacity = 6;
  Result<SampleResult> none = p.sample(0, target);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::no_data);
  p.add(frame_at(1, 1000 * kMs), 0);
  target.position_capacity = 5;
  Result<SampleResult> small = p.sample(1000 * kMs, target);
  ASSERT_FALSE(small.ok());
  EXPECT_EQ(small.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(small.error().message.find("holds 5 floats, the frame needs 6"), std::string::npos);
  target.position_capacity = 6;
  std::vector<float> normals(3);
  target.normals = normals.data();
  target.normal_capacity = normals.size();
  EXPECT_FALSE(p.sample(1000 * kMs, target).ok());
  target.positions = nullptr;
  EXPECT_FALSE(p.sample(1000 * kMs, target).ok());
  // A registration that is a mirror, or has no scale, places nothing.
  target.positions = out.data();
  target.normals = nullptr;
  RigidTransform mirror;
  mirror.rotation[2][2] = -1;
  target.model_to_world = &mirror;
  Result<SampleResult> mirrored = p.sample(1000 * kMs, target);
  ASSERT_FALSE(mirrored.ok());
  EXPECT_NE(mirrored.error().message.find("model_to_world has a rotation that is not proper"), std::string::npos)
      << mirrored.error().message;
  RigidTransform flat;
  flat.scale = 0;
  target.model_to_world = &flat;
  EXPECT_FALSE(p.sample(1000 * kMs, target).ok());
  for (float v : out) EXPECT_EQ(v, -7.0f);
  EXPECT_EQ(p.stats().refused_samples, 6u);
}

TEST(PlayoutDelay, FixedIsFixed) {
  PlayoutDelay d(42 * kMs);
  d.observe(500 * kMs, kInterval);
  EXPECT_EQ(d.delay_ns(), 42 * kMs);
}

TEST(PlayoutDelay, AdaptiveCoversTheLateFramesAndTheNextFrameInSteps) {
  PlayoutDelay d(0);
  // Frames arrive 3..6 ms after the instant they depict, one in 50 at 12 ms.
  for (int k = 0; k < 200; ++k) d.observe((k % 50 == 0 ? 12 : 3 + k % 4) * kMs, kInterval);
  // p99 of the window (12 ms) + interval (16) + margin (2) = 30, already a step.
  EXPECT_EQ(d.delay_ns(), 30 * kMs);
  EXPECT_EQ(d.delay_ns() % PlayoutDelay::kStepNs, 0);
  // A burst of late frames raises it at once.
  for (int k = 0; k < 3; ++k) d.observe(40 * kMs, kInterval);
  EXPECT_EQ(d.delay_ns(), 60 * kMs);
  // Never beyond what the frame history spans.
  for (int k = 0; k < 3; ++k) d.observe(900 * kMs, kInterval);
  EXPECT_EQ(d.delay_ns(), PlayoutDelay::kMaxNs);
  // An old frame (a late joiner's first keyframe) is not jitter.
  d.observe(30'000 * kMs, kInterval);
  EXPECT_EQ(d.delay_ns(), PlayoutDelay::kMaxNs);
}

TEST(PlayoutDelay, FallsOnlyAfterManyFramesAskedLess) {
  PlayoutDelay d(0);
  for (std::size_t k = 0; k < PlayoutDelay::kWindow; ++k) d.observe(40 * kMs, kInterval);
  EXPECT_EQ(d.delay_ns(), 60 * kMs);  // 40 + 16 + 2, rounded up
  // The late frames leave the window; the delay holds meanwhile.
  for (std::size_t k = 0; k < PlayoutDelay::kWindow; ++k) d.observe(3 * kMs, kInterval);
  EXPECT_EQ(d.delay_ns(), 60 * kMs);
  // kFallAfter frames in a row asking less: down to what they asked.
  for (std::size_t k = 0; k < PlayoutDelay::kFallAfter; ++k) d.observe(3 * kMs, kInterval);
  EXPECT_EQ(d.delay_ns(), 25 * kMs);  // 3 + 16 + 2, rounded up
}

TEST(PlayoutDelay, TwoHeadsetsWithTheSameArrivalsAgree) {
  PlayoutDelay a(0), b(0);
  for (int k = 0; k < 500; ++k) {
    const std::int64_t late = (k * 7919 % 11) * kMs;
    a.observe(late, kInterval);
    b.observe(late, kInterval);
    ASSERT_EQ(a.delay_ns(), b.delay_ns());
  }
}

// A stream vertex at (left 10, posterior 20, superior 30) mm.
TEST(VertexConvention, MapsLpsToOpenXrAndUnity) {
  const float lps[3] = {10, 20, 30};
  float out[3];
  convert(lps, 1, VertexConvention::stream_lps_mm, out);
  EXPECT_EQ(out[0], 10.0f);
  EXPECT_EQ(out[1], 20.0f);
  EXPECT_EQ(out[2], 30.0f);
  // OpenXR: X left, Y superior (up), Z anterior, metres.
  convert(lps, 1, VertexConvention::openxr, out);
  EXPECT_FLOAT_EQ(out[0], 0.010f);
  EXPECT_FLOAT_EQ(out[1], 0.030f);
  EXPECT_FLOAT_EQ(out[2], -0.020f);
  // Unity: X left, Y superior (up), Z posterior, metres.
  convert(lps, 1, VertexConvention::unity, out);
  EXPECT_FLOAT_EQ(out[0], 0.010f);
  EXPECT_FLOAT_EQ(out[1], 0.030f);
  EXPECT_FLOAT_EQ(out[2], 0.020f);
}

// A registration turning the model 90 degrees about superior (+z) and
// moving it 100, 200, 300 mm: the world is right-handed mm, OpenXR writes it
// in metres and Unity with its Z flipped.
TEST(VertexConvention, ARegistrationPlacesTheModelInTheWorld) {
  RigidTransform r;
  r.rotation = {{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
  r.translation_mm = {100, 200, 300};
  const float lps[3] = {10, 20, 30};
  const float world[3] = {100 - 20, 200 + 10, 300 + 30};
  float out[3];
  blend_transform(lps, nullptr, 0, 1, output_transform(VertexConvention::stream_lps_mm, &r), out);
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(out[k], world[k]) << k;
  blend_transform(lps, nullptr, 0, 1, output_transform(VertexConvention::openxr, &r), out);
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(out[k], world[k] / 1000) << k;
  blend_transform(lps, nullptr, 0, 1, output_transform(VertexConvention::unity, &r), out);
  EXPECT_FLOAT_EQ(out[0], world[0] / 1000);
  EXPECT_FLOAT_EQ(out[1], world[1] / 1000);
  EXPECT_FLOAT_EQ(out[2], -world[2] / 1000);
  // With a scale of 2 the model doubles about the world's origin.
  r.scale = 2;
  blend_transform(lps, nullptr, 0, 1, output_transform(VertexConvention::stream_lps_mm, &r), out);
  EXPECT_FLOAT_EQ(out[0], 100 - 40);
  EXPECT_FLOAT_EQ(out[2], 300 + 60);
}

// The AVX2 pass against the double-precision formula, blended and held, at
// sizes around its 8-vertex blocks, past the streaming-store threshold, and
// into a buffer that is not 32-byte aligned; the portable pass the same.
TEST(VertexTransform, EveryPathWritesTheBlendedTransformedVertices) {
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<float> coord(-400, 400);
  VertexTransform random;
  for (auto& row : random.m)
    for (float& v : row) v = std::uniform_real_distribution<float>(-2, 2)(rng);
  for (float& v : random.c) v = coord(rng);
  // A general one, and the conventions' own, each of which has a shorter path.
  const VertexTransform transforms[] = {random, output_transform(VertexConvention::stream_lps_mm, nullptr),
                                        output_transform(VertexConvention::openxr, nullptr),
                                        output_transform(VertexConvention::unity, nullptr)};
  const float t = 0.37f;
  for (const VertexTransform& x : transforms)
  for (const std::size_t n : {1u, 7u, 8u, 9u, 17u, 4095u, 4097u, 400'003u}) {
    std::vector<float> a(3 * n), b(3 * n);
    for (float& v : a) v = coord(rng);
    for (float& v : b) v = coord(rng);
    for (const bool blended : {true, false}) {
      for (const bool unit : {false, true}) {
        std::vector<double> want(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
          double p[3];
          for (std::size_t k = 0; k < 3; ++k) {
            const double from = a[3 * i + k], to = b[3 * i + k];
            p[k] = blended ? from + double(t) * (to - from) : from;
          }
          for (std::size_t r = 0; r < 3; ++r)
            want[3 * i + r] = double(x.m[r][0]) * p[0] + double(x.m[r][1]) * p[1] + double(x.m[r][2]) * p[2] +
                              double(x.c[r]);
          const double length = std::sqrt(want[3 * i] * want[3 * i] + want[3 * i + 1] * want[3 * i + 1] +
                                          want[3 * i + 2] * want[3 * i + 2]);
          for (std::size_t r = 0; r < 3 && unit; ++r) want[3 * i + r] /= length;
        }
        for (const std::size_t offset : {0u, 1u}) {
          SCOPED_TRACE(::testing::Message() << "transform " << (&x - transforms) << ", " << n << " vertices, blended "
                                            << blended << ", unit " << unit << ", offset " << offset);
          std::vector<float> out(3 * n + 8, std::nanf("")), portable(out);
          const float* from = a.data();
          const float* to = blended ? b.data() : nullptr;
          float* avx2_out = &out[offset];
          const bool avx2 = blend_transform_avx2(from, to, t, n, x, unit, avx2_out);
          blend_transform_portable(from, to, t, n, x, unit, &portable[offset]);
          for (std::size_t k = 0; k < 3 * n; ++k) {
            const double tolerance = unit ? 1e-5 : 2e-6 * (2000 + std::abs(want[k]));
            ASSERT_NEAR(portable[offset + k], want[k], tolerance) << k;
            if (avx2) {
              ASSERT_NEAR(out[offset + k], want[k], tolerance) << k;
            }
          }
          if (avx2) {
            EXPECT_TRUE(std::isnan(out[offset + 3 * n])) << "written past the end";
          }
        }
      }
    }
  }
}

// An octahedron around `centre` (LPS mm), wound counter-clockwise seen from
// outside (right-handed), as the stream's meshes are.
StreamDescription octahedron() {
  StreamDescription s;
  s.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  s.vertex_count = 6;
  return s;
}
const std::vector<float> kCentre = {100, -50, 20};
std::vector<float> octahedron_positions() {
  const float r = 30;
  const float d[6][3] = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  std::vector<float> p;
  for (const auto& v : d)
    for (int k = 0; k < 3; ++k) p.push_back(kCentre[std::size_t(k)] + v[k]);
  return p;
}

// Unit normals by the definition, one triangle at a time into its vertices.
std::vector<float> reference_normals(const std::vector<float>& p, const std::vector<std::uint32_t>& idx) {
  std::vector<double> sum(p.size(), 0.0);
  for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
    const float* a = &p[3 * idx[t]];
    const float* b = &p[3 * idx[t + 1]];
    const float* c = &p[3 * idx[t + 2]];
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
      u[k] = double(b[k]) - double(a[k]);
      v[k] = double(c[k]) - double(a[k]);
    }
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    for (std::size_t k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) sum[3 * idx[t + k] + std::size_t(j)] += n[j];
  }
  std::vector<float> out(p.size());
  for (std::size_t v = 0; v < p.size() / 3; ++v) {
    const double l = std::sqrt(sum[3 * v] * sum[3 * v] + sum[3 * v + 1] * sum[3 * v + 1] +
                               sum[3 * v + 2] * sum[3 * v + 2]);
    for (int j = 0; j < 3; ++j) out[3 * v + std::size_t(j)] = float(sum[3 * v + std::size_t(j)] / l);
  }
  return out;
}

// Outward: from the centre of the shape towards the vertex.
void expect_outward(const std::vector<float>& positions, const std::vector<float>& normals) {
  float centre[3] = {0, 0, 0};
  const std::size_t n = positions.size() / 3;
  for (std::size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) centre[k] += positions[3 * v + std::size_t(k)] / float(n);
  for (std::size_t v = 0; v < n; ++v) {
    float dot = 0;
    for (int k = 0; k < 3; ++k)
      dot += (positions[3 * v + std::size_t(k)] - centre[k]) * normals[3 * v + std::size_t(k)];
    EXPECT_GT(dot, 0.0f) << "vertex " << v;
  }
}

TEST(VertexNormals, MatchTheReferenceOnARandomMesh) {
  // A grid of 300 x 400 vertices (over the threaded size) with random heights.
  const std::size_t w = 300, h = 400;
  std::vector<float> p;
  std::uint32_t seed = 12345;
  const auto next = [&] { return float((seed = seed * 1664525u + 1013904223u) >> 8) / float(1 << 24); };
  for (std::size_t y = 0; y < h; ++y)
    for (std::size_t x = 0; x < w; ++x) p.insert(p.end(), {float(x), float(y), 3 * next()});
  std::vector<std::uint32_t> idx;
  for (std::uint32_t y = 0; y + 1 < h; ++y)
    for (std::uint32_t x = 0; x + 1 < w; ++x) {
      const std::uint32_t a = y * std::uint32_t(w) + x;
      idx.insert(idx.end(), {a, a + 1, a + std::uint32_t(w), a + 1, a + 1 + std::uint32_t(w), a + std::uint32_t(w)});
    }
  ASSERT_GE(w * h, VertexNormals::kThreadedFrom);
  VertexNormals normals(idx, w * h);
  std::vector<float> out(p.size());
  std::vector<float> scratch;
  normals.compute(p.data(), false, out.data(), scratch);
  const std::vector<float> want = reference_normals(p, idx);
  for (std::size_t k = 0; k < out.size(); ++k) ASSERT_NEAR(out[k], want[k], 1e-5f) << k;
  // Wound the other way, the normals flip.
  normals.compute(p.data(), true, out.data(), scratch);
  for (std::size_t k = 0; k < out.size(); ++k) ASSERT_NEAR(out[k], -want[k], 1e-5f) << k;
}

TEST(VertexNormals, PointOutwardsInOpenXrAndInUnityWithItsFlippedWinding) {
  const StreamDescription shape = octahedron();
  const std::vector<float> lps = octahedron_positions();
  for (const VertexConvention c :
       {VertexConvention::stream_lps_mm, VertexConvention::openxr, VertexConvention::unity}) {
    SCOPED_TRACE(static_cast<int>(c));
    std::vector<float> out(lps.size()), normals(lps.size());
    convert(lps.data(), 6, c, out.data());
    std::vector<std::uint32_t> wound(shape.indices.size());
    ASSERT_EQ(triangle_indices(shape, c, wound.data(), wound.size()).value(), wound.size());
    // The normals from the convention's own winding (what a renderer's
    // face culling sees) face outwards.
    const std::vector<float> by_winding = reference_normals(out, wound);
    expect_outward(out, by_winding);
    VertexNormals n(shape.indices, 6);
    std::vector<float> scratch;
    n.compute(out.data(), reverses_winding(c), normals.data(), scratch);
    for (std::size_t k = 0; k < normals.size(); ++k) EXPECT_NEAR(normals[k], by_winding[k], 1e-5f);
  }
}

TEST(VertexConvention, TriangleIndicesRefuseASmallBuffer) {
  const StreamDescription shape = octahedron();
  std::vector<std::uint32_t> out(shape.indices.size() - 1);
  Result<std::size_t> r = triangle_indices(shape, VertexConvention::unity, out.data(), out.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
  EXPECT_FALSE(triangle_indices(shape, VertexConvention::unity, nullptr, 100).ok());
}

// Two frames of the octahedron at 1000 ms and one interval later, the
// second with its superior tip pushed out by tip_mm (breathing out).
void add_octahedron_frames(Presenter& p, const std::shared_ptr<StreamDescription>& stream, float tip_mm) {
  for (std::uint64_t k = 0; k < 2; ++k) {
    auto f = std::make_shared<Frame>();
    f->seq = k + 1;
    f->generation = 1;
    f->depicts_time_ns = 1000 * kMs + std::int64_t(k) * kInterval;
    f->positions_mm = octahedron_positions();
    f->positions_mm[4 * 3 + 2] += tip_mm * float(k);
    f->stream = stream;
    p.add(f, 0);
  }
}

TEST(Presenter, WritesNormalsOfTheSampledMeshInTheConvention) {
  auto stream = std::make_shared<StreamDescription>(octahedron());
  Presenter p(fixed_delay(10));
  add_octahedron_frames(p, stream, 0);
  std::vector<float> out(18), normals(18);
  SampleTarget target{out.data(), out.size(), normals.data(), normals.size(), VertexConvention::unity};
  Result<SampleResult> r = p.sample(1018 * kMs, target);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->vertex_count, 6u);
  EXPECT_EQ(r->stream, stream);
  expect_outward(out, normals);
}

// Normals come from each frame's own, blended and turned like the vertices:
// on a frame they are the sampled mesh's normals by definition, in every
// convention and with a registration; between two frames of a breathing
// octahedron (one tip pushed out 6 mm) within a hundredth of them.
TEST(Presenter, NormalsOfEachFrameBlendedMatchTheSampledMesh) {
  auto stream = std::make_shared<StreamDescription>(octahedron());
  Presenter p(fixed_delay(10));
  add_octahedron_frames(p, stream, 6);
  RigidTransform registration;
  registration.rotation = {{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}};
  registration.translation_mm = {-300, 40, 1200};
  registration.scale = 1.5;
  for (const VertexConvention c :
       {VertexConvention::stream_lps_mm, VertexConvention::openxr, VertexConvention::unity}) {
    const RigidTransform* worlds[] = {nullptr, &registration};
    for (const RigidTransform* world : worlds) {
      for (const std::int64_t shown_ms : {1000, 1008}) {  // on the first frame; halfway
        SCOPED_TRACE(::testing::Message() << "convention " << int(c) << ", registered " << bool(world) << ", at "
                                          << shown_ms << " ms");
        std::vector<float> out(18), normals(18);
        SampleTarget target{out.data(), out.size(), normals.data(), normals.size(), c, world};
        Result<SampleResult> r = p.sample((shown_ms + 10) * kMs, target);
        ASSERT_TRUE(r.ok()) << r.error().message;
        std::vector<std::uint32_t> wound(stream->indices.size());
        ASSERT_TRUE(triangle_indices(*stream, c, wound.data(), wound.size()).ok());
        const std::vector<float> want = reference_normals(out, wound);
        const float tolerance = shown_ms == 1000 ? 1e-5f : 1e-2f;
        for (std::size_t k = 0; k < want.size(); ++k) ASSERT_NEAR(normals[k], want[k], tolerance) << k;
      }
    }
  }
}

// Frames' normals are computed as they arrive only while samples ask for
// them: not before the first ask, and no longer once kKept frames came with
// none.
TEST(FrameNormals, AreComputedAheadOnlyWhileSamplesAskForThem) {
  auto stream = std::make_shared<StreamDescription>(octahedron());
  FrameNormals normals;
  std::uint64_t seq = 0;
  const auto arrive = [&] {
    auto f = std::make_shared<Frame>();
    f->seq = ++seq;
    f->positions_mm = octahedron_positions();
    f->stream = stream;
    normals.added(f);
    return std::shared_ptr<const Frame>(f);
  };
  for (int k = 0; k < 3; ++k) arrive();
  EXPECT_EQ(normals.computed(), 0u) << "nothing asked yet";
  const std::shared_ptr<const Frame> first = arrive();
  ASSERT_NE(normals.of(first), nullptr);
  EXPECT_EQ(normals.computed(), 1u);
  for (std::size_t k = 0; k < FrameNormals::kKept; ++k) arrive();
  EXPECT_EQ(normals.computed(), 1 + FrameNormals::kKept) << "computed as they arrive";
  for (int k = 0; k < 5; ++k) arrive();
  EXPECT_EQ(normals.computed(), 1 + FrameNormals::kKept) << "no sample asked for kKept frames";
  const std::shared_ptr<const Frame> later = arrive();
  ASSERT_NE(normals.of(later), nullptr);
  EXPECT_EQ(normals.computed(), 2 + FrameNormals::kKept) << "a sample computes what it finds missing";
  arrive();
  EXPECT_EQ(normals.computed(), 3 + FrameNormals::kKept) << "and asking again computes ahead again";
}

}  // namespace
}  // namespace lungstream::sdk
