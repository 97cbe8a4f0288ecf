// The Vulkan deformer against the CPU arithmetic it must reproduce, on
// lavapipe in CI (label `vulkan`). Random inputs, never zeros.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include "lungstream/codec/codec.h"
#include "lungstream/vulkan/vulkan.h"

namespace lungstream::vulkan {
namespace {

struct Mesh {
  std::vector<float> base;
  std::vector<std::vector<float>> fields;
};

Mesh random_mesh(std::size_t vertices, std::size_t fields, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> position(-180.0f, 180.0f), displacement(-2.0f, 2.0f);
  Mesh m;
  m.base.resize(3 * vertices);
  for (float& v : m.base) v = position(rng);
  m.fields.resize(fields, std::vector<float>(3 * vertices));
  for (auto& field : m.fields)
    for (float& v : field) v = displacement(rng);
  return m;
}

// The CPU arithmetic, operation for operation, and the codec's own quantizer.
void cpu_reference(const Mesh& m, std::span<const float> scalars, const codec::Grid& grid,
                   std::vector<float>& positions, std::vector<std::int32_t>& quantized) {
  positions.resize(m.base.size());
  quantized.resize(m.base.size());
  for (std::size_t i = 0; i < m.base.size(); ++i) {
    float p = m.base[i] + scalars[0] * m.fields[0][i];
    for (std::size_t k = 1; k < m.fields.size(); ++k) p = p + scalars[k] * m.fields[k][i];
    positions[i] = p;
  }
  ASSERT_TRUE(codec::quantize(grid, positions, quantized).ok());
}

std::shared_ptr<Context> context() {
  static auto made = Context::create();
  if (!made) return nullptr;
  return *made;
}

GpuDeformer::Inputs inputs_of(const Mesh& m) {
  GpuDeformer::Inputs in;
  in.base = m.base;
  for (const auto& f : m.fields) in.fields.emplace_back(f);
  return in;
}

void expect_matches_cpu(std::size_t vertices, std::size_t fields, DeviceOverrides limits = {},
                        int frames = 3) {
  auto ctx = context();
  ASSERT_TRUE(ctx) << "no Vulkan device";
  const Mesh m = random_mesh(vertices, fields, unsigned(vertices * 31 + fields));
  const codec::Grid grid{{-200.5, -190.25, -210.1}, 0.1};
  auto gpu = GpuDeformer::create(ctx, inputs_of(m), grid, limits);
  ASSERT_TRUE(gpu.ok()) << gpu.error().message;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> scalar(0.2f, 1.7f);
  std::vector<float> cpu_positions;
  std::vector<std::int32_t> cpu_quantized;
  for (int frame = 0; frame < frames; ++frame) {
    std::vector<float> scalars(fields);
    for (float& s : scalars) s = scalar(rng);
    auto ticket = (*gpu)->submit(scalars);
    ASSERT_TRUE(ticket.ok()) << ticket.error().message;
    auto out = (*gpu)->wait(*ticket);
    ASSERT_TRUE(out.ok()) << out.error().message;
    cpu_reference(m, scalars, grid, cpu_positions, cpu_quantized);
    ASSERT_EQ(out->positions.size(), cpu_positions.size());
    std::size_t bad_positions = 0, bad_quantized = 0;
    for (std::size_t i = 0; i < cpu_positions.size(); ++i) {
      // NaN (the poison) fails this comparison too.
      if (!(std::abs(out->positions[i] - cpu_positions[i]) <= 1e-6f * std::abs(cpu_positions[i])))
        ++bad_positions;
      if (out->quantized[i] != cpu_quantized[i]) ++bad_quantized;
    }
    EXPECT_EQ(bad_positions, 0u) << vertices << " vertices, frame " << frame;
    EXPECT_EQ(bad_quantized, 0u) << vertices << " vertices, frame " << frame;
  }
}

TEST(GpuDeformer, MatchesTheCpuAtSizesAroundTheWorkgroup) {
  for (std::size_t n : {1u, 63u, 64u, 65u, 255u, 256u, 257u}) expect_matches_cpu(n, 1);
}

TEST(GpuDeformer, MatchesTheCpuAtOneHundredThousandVerticesWithSeveralFields) {
  for (std::size_t fields = 1; fields <= GpuDeformer::kMaxFields; ++fields)
    expect_matches_cpu(100'000, fields);
}

TEST(GpuDeformer, SplitsIntoDispatchesAndChunksAndStillWritesEveryVertex) {
  // One past what a single dispatch covers (2 groups of 256 invocations, each
  // one vec4 of the xyz stream: 682 2/3 vertices), and one past a chunk: every
  // output must still be written (outputs start poisoned).
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const DeviceOverrides dispatch_limit{0, 2};
  const std::size_t past_one_dispatch = 2 * 256 * 4 / 3 + 1;
  {
    const Mesh m = random_mesh(past_one_dispatch, 1, 1);
    auto gpu = GpuDeformer::create(ctx, inputs_of(m), {}, dispatch_limit);
    ASSERT_TRUE(gpu.ok());
    EXPECT_EQ((*gpu)->dispatches_per_frame(), 2u);
  }
  expect_matches_cpu(past_one_dispatch, 2, dispatch_limit);
  expect_matches_cpu(past_one_dispatch - 1, 1, dispatch_limit);  // one dispatch, exactly full
  const std::uint64_t chunk = 4096;
  const DeviceOverrides chunk_limit{chunk, 0};
  {
    const Mesh m = random_mesh(chunk + 1, 1, 2);
    auto gpu = GpuDeformer::create(ctx, inputs_of(m), {}, chunk_limit);
    ASSERT_TRUE(gpu.ok());
    EXPECT_EQ((*gpu)->chunk_count(), 2u);
  }
  expect_matches_cpu(chunk + 1, 3, chunk_limit);
  expect_matches_cpu(3 * chunk + 700, 2, DeviceOverrides{chunk, 3});
}

TEST(GpuDeformer, OnePastWhatTheDevicesOwnLimitsLetOneDispatchReach) {
  // One dispatch reaches at most its groups x 256 invocations (a vec4 each)
  // and one storage binding; lavapipe's 128 MiB binding is the tighter one.
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const DeviceInfo& device = ctx->device();
  const std::uint64_t by_groups = std::uint64_t{device.max_workgroups_x} * 256 * 4 / 3;
  const std::uint64_t by_binding = device.max_storage_buffer_range / 12;
  const std::uint64_t reach = std::min(by_groups, by_binding);
  if (reach > 20'000'000) GTEST_SKIP() << "device limits too large for CI memory";
  expect_matches_cpu(reach + 1, 1, {}, 1);
}

TEST(GpuDeformer, TheDiscreteGpuMemoryPathMatchesTheCpuToo) {
  // Device-local buffers, staging uploads and readback copies, as on a
  // discrete GPU, forced here on lavapipe: the uploads with their padding,
  // the copies back and the poison the GPU itself writes. (Lavapipe's memory
  // is coherent and its queue in order, so a missing barrier would not show.)
  const DeviceOverrides staged{0, 0, true};
  {
    auto ctx = context();
    ASSERT_TRUE(ctx);
    const Mesh m = random_mesh(10, 1, 3);
    auto forced = GpuDeformer::create(ctx, inputs_of(m), {}, staged);
    auto plain = GpuDeformer::create(ctx, inputs_of(m), {});
    ASSERT_TRUE(forced.ok() && plain.ok());
    EXPECT_TRUE((*forced)->staged_memory());
    EXPECT_EQ((*plain)->staged_memory(), ctx->device().kind == DeviceKind::discrete);
  }
  for (std::size_t n : {1u, 65u, 257u}) expect_matches_cpu(n, 1, staged);
  expect_matches_cpu(100'000, 3, staged);
  expect_matches_cpu(3 * 4096 + 700, 2, DeviceOverrides{4096, 3, true});
}

class GpuDeformerMemory : public ::testing::TestWithParam<bool> {
 protected:
  DeviceOverrides overrides() const { return {0, 0, GetParam()}; }
};
INSTANTIATE_TEST_SUITE_P(SharedAndStaged, GpuDeformerMemory, ::testing::Values(false, true),
                         [](const auto& test) { return test.param ? "staged" : "shared"; });

TEST_P(GpuDeformerMemory, TwoFramesInFlightKeepTheirOwnResults) {
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const Mesh m = random_mesh(10'000, 1, 9);
  auto gpu = GpuDeformer::create(ctx, inputs_of(m), {}, overrides());
  ASSERT_TRUE(gpu.ok());
  EXPECT_EQ((*gpu)->staged_memory(), GetParam() || ctx->device().kind == DeviceKind::discrete);
  const float a[] = {0.5f}, b[] = {1.5f};
  const auto first = (*gpu)->submit(a), second = (*gpu)->submit(b);
  ASSERT_TRUE(first.ok() && second.ok());
  auto frame_b = (*gpu)->wait(*second);
  auto frame_a = (*gpu)->wait(*first);
  ASSERT_TRUE(frame_a.ok() && frame_b.ok());
  std::vector<float> expect_a, expect_b;
  std::vector<std::int32_t> qa, qb;
  cpu_reference(m, a, {}, expect_a, qa);
  cpu_reference(m, b, {}, expect_b, qb);
  EXPECT_TRUE(std::equal(expect_a.begin(), expect_a.end(), frame_a->positions.begin()));
  EXPECT_TRUE(std::equal(expect_b.begin(), expect_b.end(), frame_b->positions.begin()));
  // A third frame reuses the first one's slot: its ticket expires.
  ASSERT_TRUE((*gpu)->submit(a).ok());
  auto expired = (*gpu)->wait(*first);
  ASSERT_FALSE(expired.ok());
  EXPECT_NE(expired.error().message.find("expired"), std::string::npos);
  EXPECT_FALSE((*gpu)->wait(99).ok());
}

TEST_P(GpuDeformerMemory, NormalsPointOutOfATetrahedron) {
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const std::vector<float> base{0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 10};
  const std::vector<float> field(12, 0.25f);
  const std::vector<std::uint32_t> indices{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  GpuDeformer::Inputs in{base, {field}, indices};
  auto gpu = GpuDeformer::create(ctx, in, {}, overrides());
  ASSERT_TRUE(gpu.ok()) << gpu.error().message;
  const float s[] = {1.0f};
  auto ticket = (*gpu)->submit(s);
  ASSERT_TRUE(ticket.ok());
  std::vector<float> normals(12);
  ASSERT_TRUE((*gpu)->normals(*ticket, normals).ok());
  // Vertex 0 sits at the corner: its normal points away from the others.
  EXPECT_LT(normals[0], 0.0f);
  EXPECT_LT(normals[1], 0.0f);
  EXPECT_LT(normals[2], 0.0f);
  for (int v = 0; v < 4; ++v) {
    const float* n = &normals[std::size_t(3 * v)];
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0f, 1e-5f) << v;
  }
  std::vector<float> wrong(5);
  EXPECT_FALSE((*gpu)->normals(*ticket, wrong).ok());
}

TEST(GpuDeformer, RefusesBadInputsAndAnImpossibleAllocation) {
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const std::vector<float> base(30, 1.0f), field(30, 1.0f), short_field(27, 1.0f);
  EXPECT_FALSE(GpuDeformer::create(ctx, {base, {}, {}}, {}).ok());
  EXPECT_FALSE(GpuDeformer::create(ctx, {base, {short_field}, {}}, {}).ok());
  EXPECT_FALSE(
      GpuDeformer::create(ctx, {base, {field}, std::vector<std::uint32_t>{0, 1, 99}}, {}).ok());
  EXPECT_FALSE(GpuDeformer::create(ctx, {base, {field}, {}}, {{0, 0, 0}, -1.0}).ok());
  auto gpu = GpuDeformer::create(ctx, {base, {field}, {}}, {});
  ASSERT_TRUE(gpu.ok());
  const float two[] = {1.0f, 2.0f}, nan[] = {std::nanf("")};
  EXPECT_FALSE((*gpu)->submit(two).ok());
  EXPECT_FALSE((*gpu)->submit(nan).ok());
}

TEST(GpuDeformer, AnAllocationTheDeviceCannotMakeIsAClearError) {
  auto ctx = context();
  ASSERT_TRUE(ctx);
  // Spans over a small buffer claiming 1.5 G vertices (18 GiB per array): the
  // check happens at allocation, before anything is read from them.
  static const float tiny[3] = {1, 2, 3};
  const std::size_t huge = std::size_t{1'500'000'000} * 3;
  const std::span<const float> claimed(tiny, huge);
  auto gpu = GpuDeformer::create(ctx, {claimed, {claimed}, {}}, {});
  ASSERT_FALSE(gpu.ok());
  EXPECT_NE(gpu.error().message.find("base positions"), std::string::npos) << gpu.error().message;
  EXPECT_NE(gpu.error().message.find("MiB"), std::string::npos) << gpu.error().message;
  EXPECT_EQ(gpu.error().message.find('\n'), std::string::npos);
  std::printf("%s\n", gpu.error().message.c_str());
}

TEST(GpuDeformer, APositionOffTheInt32GridIsAnErrorNotAWrongInteger) {
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const std::vector<float> base{1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f}, field(6, 1.0f);
  auto gpu = GpuDeformer::create(ctx, {base, {field}, {}}, {{0, 0, 0}, 1e-6});
  ASSERT_TRUE(gpu.ok());
  const float small[] = {0.5f}, huge[] = {1e6f};
  auto fine = (*gpu)->submit(small);
  ASSERT_TRUE((*gpu)->wait(*fine).ok());
  auto off = (*gpu)->submit(huge);  // 1e6 mm in micrometre steps: past 2^31
  auto frame = (*gpu)->wait(*off);
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.error().message.find("outside the int32"), std::string::npos);
}

TEST(GpuDeformer, PositionsNearHalfStepsRoundAsTheCodecRoundsThem) {
  // Where a product with 1/step and the codec's division round differently:
  // binary fractions that sit on a half step (0.25 mm / 0.1 mm is 2.5 by
  // product, 2.4999... by division), and floats nearest to (k + 1/2) steps.
  auto ctx = context();
  ASSERT_TRUE(ctx);
  Mesh m;
  for (int k = -40000; k < 40000; ++k) m.base.push_back(static_cast<float>(k / 64.0));
  for (int k = -200000; k < 200000; k += 7) {
    const float near_half = static_cast<float>((k + 0.5) * 0.1);
    m.base.push_back(near_half);
    m.base.push_back(std::nextafter(near_half, 1e9f));
  }
  while (m.base.size() % 3 != 0) m.base.push_back(1.0f);
  m.fields.push_back(std::vector<float>(m.base.size(), 0.5f));
  for (double step : {0.1, 0.05, 0.3, 1.0 / 3.0}) {
    const codec::Grid grid{{0.0, 0.0, 0.0}, step};
    auto gpu = GpuDeformer::create(ctx, inputs_of(m), grid);
    ASSERT_TRUE(gpu.ok());
    const float zero_scalar[] = {0.0f};  // the positions themselves
    auto ticket = (*gpu)->submit(zero_scalar);
    auto out = (*gpu)->wait(*ticket);
    ASSERT_TRUE(out.ok()) << out.error().message;
    std::vector<float> positions;
    std::vector<std::int32_t> quantized;
    cpu_reference(m, zero_scalar, grid, positions, quantized);
    EXPECT_TRUE(std::equal(quantized.begin(), quantized.end(), out->quantized.begin())) << step;
  }
}

TEST(GpuDeformer, QuantizesLikeTheCodecNearHalfStepsAtAnyOriginUpToTheInt32Edge) {
  // For origins floats cannot hold and several steps: floats nearest to
  // (k + 1/2) steps and their neighbours, at small k, around 2^21 and 2^22
  // steps (where floats lose the fraction) and near the int32 edge, each on
  // its own axis. Every integer must equal codec::quantize's.
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const std::array<double, 3> origins[] = {{-200.5, -190.25, -210.1},
                                           {12345.678, -9876.54321, 0.1}};
  for (const auto& origin : origins) {
    for (double step : {0.1, 0.01, 1.0 / 3.0, 1e-3}) {
      Mesh m;
      std::vector<double> ks;
      for (int k = -3000; k < 3000; k += 3) ks.push_back(k);
      for (double centre : {2097152.0, 4194304.0, 2147483000.0})
        for (int d = -40; d < 40; ++d) {
          ks.push_back(centre + d);
          ks.push_back(-centre + d);
        }
      for (double k : ks) {
        for (float nudge : {-1.0f, 0.0f, 1.0f}) {
          for (std::size_t axis = 0; axis < 3; ++axis) {
            const float near_half = static_cast<float>(origin[axis] + (k + 0.5) * step);
            m.base.push_back(nudge == 0.0f ? near_half
                                           : std::nextafter(near_half, nudge * 1e30f));
          }
        }
      }
      // Keep only positions the codec can hold, so the frame is valid.
      const codec::Grid codec_grid{origin, step};
      std::vector<std::int32_t> probe(3);
      Mesh valid;
      for (std::size_t v = 0; v < m.base.size() / 3; ++v) {
        const std::span<const float> xyz(m.base.data() + 3 * v, 3);
        if (codec::quantize(codec_grid, xyz, probe).ok())
          valid.base.insert(valid.base.end(), xyz.begin(), xyz.end());
      }
      ASSERT_GT(valid.base.size(), 3u * ks.size()) << step;
      valid.fields.push_back(std::vector<float>(valid.base.size(), 0.25f));
      const codec::Grid grid{origin, step};
      auto gpu = GpuDeformer::create(ctx, inputs_of(valid), grid);
      ASSERT_TRUE(gpu.ok()) << gpu.error().message;
      const float zero_scalar[] = {0.0f};  // the positions themselves
      auto out = (*gpu)->wait(*(*gpu)->submit(zero_scalar));
      ASSERT_TRUE(out.ok()) << out.error().message;
      std::vector<float> positions;
      std::vector<std::int32_t> quantized;
      cpu_reference(valid, zero_scalar, grid, positions, quantized);
      std::size_t differ = 0;
      for (std::size_t i = 0; i < quantized.size(); ++i) differ += quantized[i] != out->quantized[i];
      EXPECT_EQ(differ, 0u) << "origin " << origin[0] << ", step " << step;
    }
  }
}

TEST(GpuDeformer, ThePaddingPastTheLastVertexNeverRaisesTheOverflowFlag) {
  // Buffers end in a whole vec4; its padding floats are 0, which this grid
  // (origin 1e4 mm, 1e-6 mm steps) cannot hold. Only real vertices may fail.
  auto ctx = context();
  ASSERT_TRUE(ctx);
  const codec::Grid grid{{1e4, 1e4, 1e4}, 1e-6};
  for (std::size_t vertices : {5u, 6u, 7u, 8u}) {  // 1, 2, 3 and 0 padding floats
    Mesh m;
    m.base.assign(3 * vertices, 10000.0f);
    m.fields.push_back(std::vector<float>(3 * vertices, 1.0f / 128));
    auto gpu = GpuDeformer::create(ctx, inputs_of(m), grid);
    ASSERT_TRUE(gpu.ok()) << gpu.error().message;
    const float half[] = {0.5f};
    auto out = (*gpu)->wait(*(*gpu)->submit(half));
    ASSERT_TRUE(out.ok()) << vertices << " vertices: " << out.error().message;
    ASSERT_EQ(out->quantized.size(), 3 * vertices);
    for (std::int32_t q : out->quantized) EXPECT_EQ(q, 3906);  // 1/256 mm in micrometre steps
  }
}

TEST(VulkanDevices, SelectionPrefersRealGpusAndHonoursTheOverride) {
  std::vector<DeviceInfo> devices(3);
  devices[0].name = "llvmpipe (LLVM 15)";
  devices[0].kind = DeviceKind::cpu;
  devices[1].name = "Intel UHD";
  devices[1].kind = DeviceKind::integrated;
  devices[2].name = "NVIDIA H100";
  devices[2].kind = DeviceKind::discrete;
  EXPECT_EQ(*choose_device(devices, ""), 2u);
  EXPECT_EQ(*choose_device(devices, "0"), 0u);
  EXPECT_EQ(*choose_device(devices, "intel"), 1u);
  EXPECT_FALSE(choose_device(devices, "7").ok());
  auto missing = choose_device(devices, "radeon");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("llvmpipe"), std::string::npos);
  devices.pop_back();
  EXPECT_EQ(*choose_device(devices, ""), 1u);
}

TEST(VulkanDevices, TheContextSaysWhichDeviceItChose) {
  auto ctx = context();
  ASSERT_TRUE(ctx);
  EXPECT_FALSE(ctx->device().name.empty());
  EXPECT_NE(ctx->device().describe().find("Vulkan 1."), std::string::npos);
  auto devices = list_devices();
  ASSERT_TRUE(devices.ok());
  EXPECT_FALSE(devices->empty());
  EXPECT_FALSE(Context::create("no-such-gpu").ok());
}

}  // namespace
}  // namespace lungstream::vulkan

// A device cannot be lost on purpose here; what the user reads when it happens
// is the conversion every public function applies to a failed call.
#include "../../compute/vulkan/src/check.h"

namespace lungstream::vulkan {
namespace {

TEST(VulkanErrors, ALostDeviceIsNamedAndExplainedInOneLine) {
  const detail::VulkanError lost(VK_ERROR_DEVICE_LOST, "waiting for frame 7 (vkWaitForFences)");
  const Error error = detail::to_error(lost);
  EXPECT_EQ(error.code, Error::Code::unsupported);
  EXPECT_EQ(error.message,
            "Vulkan: waiting for frame 7 (vkWaitForFences) failed: VK_ERROR_DEVICE_LOST (the GPU "
            "was lost: reset, crashed or removed)");
  EXPECT_NE(detail::to_error(detail::VulkanError(VK_ERROR_OUT_OF_DEVICE_MEMORY, "vkAllocateMemory"))
                .message.find("out of GPU memory"),
            std::string::npos);
  EXPECT_EQ(detail::result_name(static_cast<VkResult>(-12345)), "VkResult(-12345)");
}

}  // namespace
}  // namespace lungstream::vulkan
