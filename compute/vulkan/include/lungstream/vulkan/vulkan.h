// The Vulkan compute path: a context (instance, device, compute queue) and the
// GPU deformer that runs shaders/deform.comp (deform and quantize in one pass)
// and normals.comp.
//
// Contract: nothing here throws. Every function that can fail returns an
// Error whose message names the Vulkan call and what its result means
// (Code::unsupported: no loader, no device, an allocation or a device that
// failed; Code::invalid_argument: inputs that do not fit together). Vulkan is
// loaded at run time, so a machine without it gets an Error, not a crash.
// Vulkan headers are not needed to use this header. The deformer factory for
// the whole project (make_deformer) lives here, the lowest module that knows
// both backends.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lungstream/codec/codec.h"
#include "lungstream/deform/deform.h"
#include "lungstream/result.h"

namespace lungstream::vulkan {

enum class DeviceKind { discrete, integrated, virtual_gpu, cpu, other };
std::string_view kind_name(DeviceKind kind);

struct DeviceInfo {
  std::uint32_t index = 0;  // position in the driver's list, what --gpu INDEX means
  std::string name;
  DeviceKind kind = DeviceKind::other;
  std::uint32_t api_version = 0;
  std::uint64_t max_storage_buffer_range = 0;  // bytes one shader binding can see
  std::uint32_t max_workgroups_x = 0;          // groups in one dispatch along x
  std::uint32_t storage_offset_alignment = 0;  // bytes
  bool float64 = false;                        // shaderFloat64: exact quantization on the GPU
  std::string describe() const;                // "llvmpipe (cpu, Vulkan 1.3)"
};

// Every Vulkan device of the machine. Errors: no loader, no driver, no device.
Result<std::vector<DeviceInfo>> list_devices();

// The device to use: `request` empty picks discrete, then integrated, then
// virtual, then CPU implementations (lavapipe); a number is an index; anything
// else the first device whose name contains it (ignoring case).
// Error (invalid_argument): nothing matches the request.
Result<std::size_t> choose_device(const std::vector<DeviceInfo>& devices, std::string_view request);

// An instance and a logical device with one compute queue.
class Context {
 public:
  // `gpu_request` as for choose_device.
  static Result<std::shared_ptr<Context>> create(std::string_view gpu_request = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& device() const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  explicit Context(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The memory-bandwidth floor of the device: the median time, over `repeats`
// runs, for the GPU to copy `bytes` within its own memory, or (to_host) into
// host memory it reads back, fence to fence. Errors: allocation, a lost device.
Result<double> copy_time_ms(const Context& context, std::uint64_t bytes, bool to_host,
                            int repeats = 7);

// Limits below the device's own and a memory layout the device would not
// choose, so tests reach paths this machine does not take on its own: the
// splitting with small meshes, and a discrete GPU's memory on lavapipe.
struct DeviceOverrides {
  std::uint64_t max_chunk_vertices = 0;       // vertices one storage binding covers; 0: device's
  std::uint32_t max_groups_per_dispatch = 0;  // workgroups (256 vec4s) per dispatch; 0: device's
  bool staged_memory = false;  // device-local buffers, staging uploads, readback copies
};

// Positions = base + sum_k scalar_k * field_k on the GPU, quantized to the
// codec's grid (codec::quantize's integers, exactly), and optionally normals. Buffers are made once, at create. Two frames can be in
// flight: frame k+1 computes while frame k is read back and encoded.
class GpuDeformer {
 public:
  static constexpr std::size_t kMaxFields = 4;

  struct Inputs {
    std::span<const float> base;                 // xyz per vertex, mm
    std::vector<std::span<const float>> fields;  // 1..kMaxFields, each like base
    std::span<const std::uint32_t> indices;      // triangles; only needed for normals
  };

  // Uploads the inputs (they are copied; the spans need not outlive the call).
  // Errors: empty or mismatched inputs, no fields or too many, an index out of
  // range, a device without shaderFloat64 (the exact quantizer needs it), or a
  // failed allocation.
  static Result<std::unique_ptr<GpuDeformer>> create(std::shared_ptr<Context> context,
                                                     const Inputs& inputs,
                                                     const codec::Grid& grid,
                                                     DeviceOverrides overrides = {});
  ~GpuDeformer();

  std::size_t vertex_count() const;
  std::size_t field_count() const;
  std::size_t chunk_count() const;           // storage-binding pieces the mesh is split into
  std::size_t dispatches_per_frame() const;  // deform (and quantize) dispatches
  // Device-local buffers reached through staging and readback copies (a
  // discrete GPU, or DeviceOverrides::staged_memory), not shared memory.
  bool staged_memory() const;

  // Starts a frame for `scalars` (one per field) and returns its ticket. When
  // two frames are in flight, waits for the older first (its views expire).
  Result<std::uint64_t> submit(std::span<const float> scalars);

  struct Frame {
    std::span<const float> positions;         // xyz per vertex
    std::span<const std::int32_t> quantized;  // xyz per vertex, grid units
  };
  // Waits for frame `ticket`. The views stay valid until frame ticket + 2 is
  // submitted. Errors: an unknown or expired ticket, a lost device, a position
  // outside the int32 quantization grid.
  Result<Frame> wait(std::uint64_t ticket);

  // Normals of frame `ticket`'s positions (after wait) into `out`, 3 floats per
  // vertex. Errors: no indices were given, a wrong-sized `out`, an expired ticket.
  Status normals(std::uint64_t ticket, std::span<float> out);

  struct Impl;

 private:
  explicit GpuDeformer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The deform::Deformer contract on the GPU, for one displacement field: the
// same positions as the CPU reference, bit for bit (the model's int16 field is
// converted to float exactly and scaled by the same float factor), and the
// same integers (the shader quantizes in float64).
class VulkanDeformer final : public deform::Deformer {
 public:
  // Errors: those of GpuDeformer::create.
  static Result<std::unique_ptr<VulkanDeformer>> create(
      std::shared_ptr<const deform::DeformationModel> model, std::shared_ptr<Context> context,
      const codec::Grid& grid = {});

  std::string_view backend() const override { return "vulkan"; }
  unsigned threads() const override { return 1; }
  const deform::DeformationModel& model() const override { return *model_; }
  const codec::Grid& grid() const override { return grid_; }
  Result<std::uint64_t> submit(double s) override;
  Result<Frame> wait(std::uint64_t ticket) override;
  void deform(double s, std::span<float> positions) override;
  // On the GPU when `positions` are the last frame waited for, else the CPU
  // reference (deform::vertex_normals).
  void normals(std::span<const float> positions, std::span<float> normals) override;

  const Context& context() const { return *context_; }

 private:
  VulkanDeformer(std::shared_ptr<const deform::DeformationModel> model,
                 std::shared_ptr<Context> context, std::unique_ptr<GpuDeformer> gpu,
                 const codec::Grid& grid);
  std::shared_ptr<const deform::DeformationModel> model_;
  std::shared_ptr<Context> context_;
  std::unique_ptr<GpuDeformer> gpu_;
  codec::Grid grid_;
  std::uint64_t last_ticket_ = 0;
};

// The project's deformer factory. `cpu` and `vulkan` force a backend (vulkan
// fails with the reason when it cannot run). `automatic` takes Vulkan on a real
// GPU and the CPU reference when the only device is a CPU implementation such
// as lavapipe (the CPU loop is faster there), when Vulkan is missing, or when
// the GPU deformer cannot be made; an explicit `gpu` request is honoured even
// for a CPU device. The choice and its reason are logged once (spdlog info).
// Errors: no model, an invalid grid or thread count, a forced backend that
// cannot run, a `gpu` request that matches no device.
Result<std::unique_ptr<deform::Deformer>> make_deformer(
    std::shared_ptr<const deform::DeformationModel> model, const deform::DeformerOptions& options);

}  // namespace lungstream::vulkan
