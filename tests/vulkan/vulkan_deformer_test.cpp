// The Vulkan deformer behind the deform::Deformer contract, against the CPU
// reference on the built-in lung; and the factory's choices.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <iterator>

#include "lungstream/vulkan/vulkan.h"

namespace lungstream::vulkan {
namespace {

std::shared_ptr<const deform::DeformationModel> lung_model(std::size_t vertices) {
  auto lung = mesh::builtin_lung(vertices);
  EXPECT_TRUE(lung.ok());
  auto model = deform::build_model(*lung);
  EXPECT_TRUE(model.ok()) << (model.ok() ? "" : model.error().message);
  return std::make_shared<const deform::DeformationModel>(std::move(model).value());
}

TEST(VulkanDeformer, GivesTheCpuReferencePositionsOnTheBuiltinLung) {
  const auto model = lung_model(20'000);
  auto context = Context::create();
  ASSERT_TRUE(context.ok()) << context.error().message;
  auto gpu = VulkanDeformer::create(model, *context);
  ASSERT_TRUE(gpu.ok()) << gpu.error().message;
  auto cpu = deform::make_cpu_deformer(model, 2, {});
  ASSERT_TRUE(cpu.ok());
  EXPECT_EQ((*gpu)->backend(), "vulkan");
  std::vector<float> on_gpu(model->base.size()), on_cpu(model->base.size());
  for (double volume : {2400.0, 2650.0, 2900.0, 2525.5}) {
    auto s = model->scalar_for_breath(volume, 2400.0);
    ASSERT_TRUE(s.ok());
    (*gpu)->deform(*s, on_gpu);
    (*cpu)->deform(*s, on_cpu);
    std::size_t different = 0;
    for (std::size_t i = 0; i < on_cpu.size(); ++i)
      different += !(std::abs(on_gpu[i] - on_cpu[i]) <= 1e-6f * std::abs(on_cpu[i]));
    EXPECT_EQ(different, 0u) << "at " << volume << " ml";
  }
  // Normals of the last frame come from the GPU and agree with the CPU's.
  std::vector<float> n_gpu(on_gpu.size()), n_cpu(on_gpu.size());
  (*gpu)->normals(on_gpu, n_gpu);
  deform::vertex_normals(on_gpu, model->indices, n_cpu);
  double worst = 0.0;
  for (std::size_t i = 0; i < n_cpu.size(); ++i)
    worst = std::max(worst, double(std::abs(n_gpu[i] - n_cpu[i])));
  EXPECT_LT(worst, 1e-4);
}

// What the server relies on: the same contract, two frames in flight, gives
// the CPU reference's integers on the stream's grid, whichever backend runs.
TEST(VulkanDeformer, ThePipelinedFormGivesTheCpuReferencesIntegers) {
  const auto model = lung_model(20'000);
  auto grid = codec::grid_around(model->base, 0.1);
  ASSERT_TRUE(grid.ok());
  auto context = Context::create();
  ASSERT_TRUE(context.ok()) << context.error().message;
  auto made_gpu = VulkanDeformer::create(model, *context, *grid);
  ASSERT_TRUE(made_gpu.ok()) << made_gpu.error().message;
  auto made_cpu = deform::make_cpu_deformer(model, 2, *grid);
  ASSERT_TRUE(made_cpu.ok());
  std::unique_ptr<deform::Deformer> gpu = std::move(made_gpu).value(), cpu = std::move(made_cpu).value();
  const double scalars[] = {0.0, 250.0, 475.5, -30.0};
  std::vector<std::uint64_t> gpu_tickets, cpu_tickets;
  for (std::size_t i = 0; i < std::size(scalars); ++i) {
    auto g = gpu->submit(scalars[i]);
    auto c = cpu->submit(scalars[i]);
    ASSERT_TRUE(g.ok() && c.ok());
    gpu_tickets.push_back(*g);
    cpu_tickets.push_back(*c);
    if (i == 0) continue;  // two in flight, then the older is waited for
    for (std::size_t k : {i - 1, i}) {
      auto on_gpu = gpu->wait(gpu_tickets[k]);
      auto on_cpu = cpu->wait(cpu_tickets[k]);
      ASSERT_TRUE(on_gpu.ok() && on_cpu.ok());
      EXPECT_TRUE(std::equal(on_cpu->quantized.begin(), on_cpu->quantized.end(),
                             on_gpu->quantized.begin()))
          << "s = " << scalars[k];
      std::size_t different = 0;
      for (std::size_t j = 0; j < on_cpu->positions.size(); ++j)
        different += !(std::abs(on_gpu->positions[j] - on_cpu->positions[j]) <=
                       1e-6f * std::abs(on_cpu->positions[j]));
      EXPECT_EQ(different, 0u) << "s = " << scalars[k];
    }
  }
}

TEST(DeformerFactory, AutoKeepsTheCpuWhenTheOnlyVulkanDeviceIsACpu) {
  const auto model = lung_model(2'000);
  auto devices = list_devices();
  ASSERT_TRUE(devices.ok());
  auto chosen = choose_device(*devices, "");
  ASSERT_TRUE(chosen.ok());
  auto automatic = make_deformer(model, deform::DeformerOptions{});
  ASSERT_TRUE(automatic.ok()) << automatic.error().message;
  if ((*devices)[*chosen].kind == DeviceKind::cpu) {
    EXPECT_EQ((*automatic)->backend(), "cpu");
  } else {
    EXPECT_EQ((*automatic)->backend(), "vulkan");
  }
  auto forced = make_deformer(model, deform::DeformerOptions{deform::Backend::vulkan, 0, "", {}});
  ASSERT_TRUE(forced.ok()) << forced.error().message;
  EXPECT_EQ((*forced)->backend(), "vulkan");
  auto cpu = make_deformer(model, deform::DeformerOptions{deform::Backend::cpu, 1, "", {}});
  ASSERT_TRUE(cpu.ok());
  EXPECT_EQ((*cpu)->backend(), "cpu");
  EXPECT_EQ((*cpu)->threads(), 1u);
  // Naming a device asks for Vulkan on it, CPU implementation or not.
  auto named = make_deformer(model, deform::DeformerOptions{deform::Backend::automatic, 0, "0", {}});
  ASSERT_TRUE(named.ok());
  EXPECT_EQ((*named)->backend(), "vulkan");
  EXPECT_FALSE(
      make_deformer(model, deform::DeformerOptions{deform::Backend::vulkan, 0, "no-such-gpu", {}}).ok());
}

TEST(DeformerFactory, AMachineWithoutAVulkanDriverRunsOnTheCpu) {
  const auto model = lung_model(2'000);
  // The loader finds no driver: what a machine with no GPU stack looks like.
  ::setenv("VK_ICD_FILENAMES", "/nonexistent/lungstream-no-driver.json", 1);
  ::setenv("VK_DRIVER_FILES", "/nonexistent/lungstream-no-driver.json", 1);
  auto automatic = make_deformer(model, deform::DeformerOptions{});
  auto forced = make_deformer(model, deform::DeformerOptions{deform::Backend::vulkan, 0, "", {}});
  ::unsetenv("VK_ICD_FILENAMES");
  ::unsetenv("VK_DRIVER_FILES");
  ASSERT_TRUE(automatic.ok()) << automatic.error().message;
  EXPECT_EQ((*automatic)->backend(), "cpu");
  ASSERT_FALSE(forced.ok());
  EXPECT_EQ(forced.error().code, Error::Code::unsupported);
  EXPECT_EQ(forced.error().message.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace lungstream::vulkan
