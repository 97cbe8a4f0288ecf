// The Deformer contract on the GPU, and the factory that chooses a backend.
#include <spdlog/spdlog.h>

#include <cstring>
#include <stdexcept>

#include "lungstream/vulkan/vulkan.h"

namespace lungstream::vulkan {

VulkanDeformer::VulkanDeformer(std::shared_ptr<const deform::DeformationModel> model,
                               std::shared_ptr<Context> context, std::unique_ptr<GpuDeformer> gpu,
                               const codec::Grid& grid)
    : model_(std::move(model)), context_(std::move(context)), gpu_(std::move(gpu)), grid_(grid) {}

Result<std::unique_ptr<VulkanDeformer>> VulkanDeformer::create(
    std::shared_ptr<const deform::DeformationModel> model, std::shared_ptr<Context> context,
    const codec::Grid& grid) {
  if (!model || model->vertex_count() == 0) return invalid_argument("Vulkan deformer: no model");
  // int16 -> float is exact, so the GPU sees the very steps the CPU reads.
  const std::vector<float> field(model->field.begin(), model->field.end());
  GpuDeformer::Inputs inputs{model->base, {field}, model->indices};
  auto gpu = GpuDeformer::create(context, inputs, grid);
  if (!gpu) return gpu.error();
  return std::unique_ptr<VulkanDeformer>(
      new VulkanDeformer(std::move(model), std::move(context), std::move(gpu).value(), grid));
}

Result<std::uint64_t> VulkanDeformer::submit(double s) {
  // The shader's scalar for the model's s, rounded as the CPU rounds it.
  const float scalar = static_cast<float>(s * static_cast<double>(model_->field_scale));
  return gpu_->submit(std::span<const float>(&scalar, 1));
}

Result<deform::Deformer::Frame> VulkanDeformer::wait(std::uint64_t ticket) {
  auto frame = gpu_->wait(ticket);
  if (!frame) return frame.error();
  last_ticket_ = ticket;
  return Frame{frame->positions, frame->quantized};
}

void VulkanDeformer::deform(double s, std::span<float> positions) {
  if (positions.size() != model_->base.size())
    throw std::invalid_argument("Vulkan deformer: positions must hold 3 floats per vertex");
  auto ticket = submit(s);
  if (!ticket) throw std::runtime_error(ticket.error().message);
  auto frame = wait(*ticket);
  if (!frame) throw std::runtime_error(frame.error().message);
  std::memcpy(positions.data(), frame->positions.data(), positions.size_bytes());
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
    std::shared_ptr<const deform::DeformationModel> model, const deform::DeformerOptions& options,
    const std::string& why) {
  auto deformer = deform::make_cpu_deformer(std::move(model), options.threads, options.grid);
  if (deformer)
    spdlog::info("deformer: cpu reference, {} threads ({})", (*deformer)->threads(), why);
  return deformer;
}

Result<std::unique_ptr<deform::Deformer>> vulkan_deformer(
    std::shared_ptr<const deform::DeformationModel> model, const deform::DeformerOptions& options) {
  auto context = Context::create(options.gpu);
  if (!context) return context.error();
  auto deformer = VulkanDeformer::create(std::move(model), *context, options.grid);
  if (!deformer) return deformer.error();
  spdlog::info("deformer: vulkan on {}", (*context)->device().describe());
  return std::unique_ptr<deform::Deformer>(std::move(deformer).value());
}

}  // namespace

Result<std::unique_ptr<deform::Deformer>> make_deformer(
    std::shared_ptr<const deform::DeformationModel> model, const deform::DeformerOptions& options) {
  if (!model || model->vertex_count() == 0) return invalid_argument("deformer: no model");
  if (options.threads > 1024) return invalid_argument("deformer: at most 1024 threads");
  if (auto status = codec::validate(options.grid); !status) return status.error();
  switch (options.backend) {
    case deform::Backend::cpu:
      return cpu_deformer(std::move(model), options, "--deformer cpu");
    case deform::Backend::vulkan:
      return vulkan_deformer(std::move(model), options);
    case deform::Backend::automatic:
      break;
  }
  auto devices = list_devices();
  if (!devices) return cpu_deformer(std::move(model), options, devices.error().message);
  auto chosen = choose_device(*devices, options.gpu);
  if (!chosen) return chosen.error();
  const DeviceInfo& device = (*devices)[*chosen];
  if (device.kind == DeviceKind::cpu && options.gpu.empty())
    return cpu_deformer(std::move(model), options,
                        "the only Vulkan device, " + device.name +
                            ", is a CPU implementation; the CPU loop is faster");
  auto gpu = vulkan_deformer(model, options);
  if (gpu) return gpu;
  spdlog::warn("deformer: Vulkan on {} failed ({})", device.name, gpu.error().message);
  return cpu_deformer(std::move(model), options, "Vulkan failed");
}

}  // namespace lungstream::vulkan
