// The Deformer contract on the GPU, and the factory that chooses a backend.
#include <spdlog/spdlog.h>

#include <cstring>
#include <stdexcept>

#include "lungstream/vulkan/vulkan.h"

namespace lungstream::vulkan {

VulkanDeformer::VulkanDeformer(std::shared_ptr<const deform::DeformationModel> model,
                               std::shared_ptr<Context> context, std::unique_ptr<GpuDeformer> gpu)
    : model_(std::move(model)), context_(std::move(context)), gpu_(std::move(gpu)) {}

Result<std::unique_ptr<VulkanDeformer>> VulkanDeformer::create(
    std::shared_ptr<const deform::DeformationModel> model, std::shared_ptr<Context> context,
    const QuantizationGrid& grid) {
  if (!model || model->vertex_count() == 0) return invalid_argument("Vulkan deformer: no model");
  // int16 -> float is exact, so the GPU sees the very steps the CPU reads.
  const std::vector<float> field(model->field.begin(), model->field.end());
  GpuDeformer::Inputs inputs{model->base, {field}, model->indices};
  auto gpu = GpuDeformer::create(context, inputs, grid);
  if (!gpu) return gpu.error();
  return std::unique_ptr<VulkanDeformer>(
      new VulkanDeformer(std::move(model), std::move(context), std::move(gpu).value()));
}

float VulkanDeformer::scalar_for(double s) const {
  return static_cast<float>(s * static_cast<double>(model_->field_scale));  // as the CPU does
}

void VulkanDeformer::deform(double s, std::span<float> positions) {
  if (positions.size() != model_->base.size())
    throw std::invalid_argument("Vulkan deformer: positions must hold 3 floats per vertex");
  const float scalar = scalar_for(s);
  auto ticket = gpu_->submit(std::span<const float>(&scalar, 1));
  if (!ticket) throw std::runtime_error(ticket.error().message);
  auto frame = gpu_->wait(*ticket);
  if (!frame) throw std::runtime_error(frame.error().message);
  std::memcpy(positions.data(), frame->positions.data(), positions.size_bytes());
  last_ticket_ = *ticket;
}

void VulkanDeformer::normals(std::span<const float> positions, std::span<float> normals) {
  if (positions.size() != model_->base.size() || normals.size() != positions.size())
    throw std::invalid_argument("Vulkan deformer: positions and normals need 3 floats per vertex");
  if (last_ticket_ != 0) {
    auto frame = gpu_->wait(last_ticket_);
    if (frame &&
        std::memcmp(frame->positions.data(), positions.data(), positions.size_bytes()) == 0 &&
        gpu_->normals(last_ticket_, normals).ok())
      return;
  }
  deform::vertex_normals(positions, model_->indices, normals);
}

namespace {

Result<std::unique_ptr<deform::Deformer>> cpu_deformer(
    std::shared_ptr<const deform::DeformationModel> model, unsigned threads,
    const std::string& why) {
  auto deformer = deform::make_deformer(std::move(model), {deform::Backend::cpu, threads});
  if (deformer)
    spdlog::info("deformer: cpu reference, {} threads ({})", (*deformer)->threads(), why);
  return deformer;
}

Result<std::unique_ptr<deform::Deformer>> vulkan_deformer(
    std::shared_ptr<const deform::DeformationModel> model, const DeformerChoice& choice) {
  auto context = Context::create(choice.gpu);
  if (!context) return context.error();
  auto deformer = VulkanDeformer::create(std::move(model), *context, choice.grid);
  if (!deformer) return deformer.error();
  spdlog::info("deformer: vulkan on {}", (*context)->device().describe());
  return std::unique_ptr<deform::Deformer>(std::move(deformer).value());
}

}  // namespace

Result<std::unique_ptr<deform::Deformer>> make_deformer(
    std::shared_ptr<const deform::DeformationModel> model, const DeformerChoice& choice) {
  if (!model || model->vertex_count() == 0) return invalid_argument("deformer: no model");
  switch (choice.backend) {
    case deform::Backend::cpu:
      return cpu_deformer(std::move(model), choice.threads, "--deformer cpu");
    case deform::Backend::vulkan:
      return vulkan_deformer(std::move(model), choice);
    case deform::Backend::automatic:
      break;
  }
  auto devices = list_devices();
  if (!devices) return cpu_deformer(std::move(model), choice.threads, devices.error().message);
  auto chosen = choose_device(*devices, choice.gpu);
  if (!chosen) return chosen.error();
  const DeviceInfo& device = (*devices)[*chosen];
  if (device.kind == DeviceKind::cpu && choice.gpu.empty())
    return cpu_deformer(std::move(model), choice.threads,
                        "the only Vulkan device, " + device.name +
                            ", is a CPU implementation; the CPU loop is faster");
  auto gpu = vulkan_deformer(model, choice);
  if (gpu) return gpu;
  spdlog::warn("deformer: Vulkan on {} failed ({})", device.name, gpu.error().message);
  return cpu_deformer(std::move(model), choice.threads, "Vulkan failed");
}

}  // namespace lungstream::vulkan
