// The GPU deformer: buffers made once per mesh, two frame slots in flight, the
// mesh split into storage-binding chunks and each chunk into dispatches that
// fit the device's limits.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <functional>
#include <string>

#include "buffers.h"
#include "check.h"
#include "lungstream/shaders/shaders.h"
#include "pipeline.h"

namespace lungstream::vulkan {
namespace {

using namespace detail;

constexpr std::uint32_t kGroupSize = 256;       // local_size_x of every shader
constexpr std::uint32_t kPoison = 0x7fffffffu;  // a NaN float, INT_MAX int: no frame writes it
constexpr std::uint64_t kFrameTimeoutNs = 120'000'000'000ull;
constexpr VkDeviceSize kVertexBytes = 3 * sizeof(float);
constexpr VkDeviceSize kItemBytes = 16;  // deform.comp takes one vec4 of the xyz stream

// Bytes of an xyz float (or int) stream of `vertices`, padded to whole vec4s.
VkDeviceSize stream_bytes(std::uint64_t vertices) {
  return (vertices * kVertexBytes + kItemBytes - 1) / kItemBytes * kItemBytes;
}
// The vec4s that cover `vertices`' floats.
std::uint64_t items_of(std::uint64_t vertices) { return stream_bytes(vertices) / kItemBytes; }

// deform.comp's push constants (std430: the doubles start at byte 32). Every
// push starts with the items (vec4s or vertices) of the chunk and the first
// item of the dispatch, which dispatch_chunk fills in.
struct DeformPush {
  std::uint32_t count, first, float_count, field_count;
  float scalars[4];
  double origin_x, origin_y, origin_z, step, inverse_step;
};
static_assert(offsetof(DeformPush, origin_x) == 32 && sizeof(DeformPush) == 72);
struct NormalsPush {
  std::uint32_t count, first;  // vertices
};

struct Chunk {
  std::uint64_t first = 0, count = 0;  // vertices
};

void poison(const Buffer& buffer) {
  auto* words = static_cast<std::uint32_t*>(buffer.mapped);
  std::fill(words, words + buffer.bytes / 4, kPoison);
}

}  // namespace

struct GpuDeformer::Impl {
  std::shared_ptr<Context> owner;  // first member: the device outlives everything below
  const Context::Impl& vk;
  std::size_t vertices = 0, fields = 0, triangles = 0;
  bool normals_fit = false;  // the mesh fits one storage binding, as the normals gather needs
  codec::Grid grid;
  bool staged = false;  // device-local buffers and copies (discrete GPUs, or forced)
  std::uint32_t groups_per_dispatch = 0;
  std::vector<Chunk> chunks;

  ComputePipeline deform, normals;
  Buffer base;
  std::vector<Buffer> field_buffers;
  Buffer indices, triangle_offsets, vertex_triangles;  // normals only
  DeviceObject<VkDescriptorPool> descriptors;
  DeviceObject<VkCommandPool> commands;

  struct Slot {
    Buffer positions, quantized;                                    // written by the shaders
    Buffer flags;                                                   // the grid overflow flag
    Buffer positions_readback, quantized_readback, flags_readback;  // staged only
    DeviceObject<VkFence> fence;
    VkCommandBuffer command = VK_NULL_HANDLE;
    std::vector<VkDescriptorSet> deform_sets;  // one per chunk
    VkDescriptorSet normals_set = VK_NULL_HANDLE;
    std::uint64_t ticket = 0;  // the frame it holds, 0 for none
    bool in_flight = false;
  };
  Slot slots[2];
  Buffer normals_out, normals_readback;
  DeviceObject<VkFence> normals_fence;
  VkCommandBuffer normals_command = VK_NULL_HANDLE;
  std::uint64_t next_ticket = 1;

  explicit Impl(std::shared_ptr<Context> context) : owner(std::move(context)), vk(owner->impl()) {}
  ~Impl() {
    if (vk.device.get() != VK_NULL_HANDLE) vk.api->vkDeviceWaitIdle(vk.device.get());
  }

  Placement inputs_placement() const { return staged ? Placement::device : Placement::shared; }
  Placement outputs_placement() const { return staged ? Placement::device : Placement::shared; }

  void setup(const Inputs& inputs, DeviceOverrides overrides);
  void plan_chunks(DeviceOverrides overrides);
  // Copies `bytes` of `data` to the start of `target` and zeroes the rest (padding).
  void upload(const Buffer& target, const void* data, VkDeviceSize bytes, const std::string& what);
  void make_slot(Slot& slot, int index);
  void write_descriptors(Slot& slot);
  void record_frame(Slot& slot, std::span<const float> scalars);
  void wait_slot(Slot& slot);
  VkFence make_fence();
  VkCommandBuffer make_command_buffer();
  void submit_and_wait(VkCommandBuffer command, VkFence fence);
  // Records commands into a fresh command buffer, submits them and waits (setup only).
  void run_once(const std::function<void(VkCommandBuffer)>& record);

  template <typename Push>
  void dispatch_chunk(VkCommandBuffer command, const ComputePipeline& pipeline, VkDescriptorSet set,
                      Push push, std::uint64_t count);
};

void GpuDeformer::Impl::plan_chunks(DeviceOverrides overrides) {
  const DeviceInfo& device = vk.info;
  const std::uint64_t alignment = std::max<std::uint64_t>(1, device.storage_offset_alignment);
  std::uint64_t chunk_vertices = device.max_storage_buffer_range / kVertexBytes;
  if (overrides.max_chunk_vertices > 0)
    chunk_vertices = std::min<std::uint64_t>(chunk_vertices, overrides.max_chunk_vertices);
  // Chunk offsets in bytes must respect the binding alignment, and start at a
  // whole vec4 (a multiple of 4 vertices); both are powers of two.
  const std::uint64_t multiple = std::max<std::uint64_t>(alignment, 4);
  chunk_vertices = std::max(multiple, chunk_vertices / multiple * multiple);
  groups_per_dispatch = device.max_workgroups_x;
  if (overrides.max_groups_per_dispatch > 0)
    groups_per_dispatch = std::min(groups_per_dispatch, overrides.max_groups_per_dispatch);
  for (std::uint64_t first = 0; first < vertices; first += chunk_vertices)
    chunks.push_back({first, std::min<std::uint64_t>(chunk_vertices, vertices - first)});
}

VkFence GpuDeformer::Impl::make_fence() {
  VkFenceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  VkFence fence = VK_NULL_HANDLE;
  check(vk.api->vkCreateFence(vk.device.get(), &info, nullptr, &fence), "vkCreateFence");
  return fence;
}

VkCommandBuffer GpuDeformer::Impl::make_command_buffer() {
  VkCommandBufferAllocateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  info.commandPool = commands.get();
  info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  info.commandBufferCount = 1;
  VkCommandBuffer command = VK_NULL_HANDLE;
  check(vk.api->vkAllocateCommandBuffers(vk.device.get(), &info, &command),
        "vkAllocateCommandBuffers");
  return command;
}

void GpuDeformer::Impl::submit_and_wait(VkCommandBuffer command, VkFence fence) {
  const VulkanApi& api = *vk.api;
  check(api.vkResetFences(vk.device.get(), 1, &fence), "vkResetFences");
  VkSubmitInfo submit{};
  submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &command;
  check(api.vkQueueSubmit(vk.queue, 1, &submit, fence), "vkQueueSubmit");
  check(api.vkWaitForFences(vk.device.get(), 1, &fence, VK_TRUE, kFrameTimeoutNs),
        "waiting for the GPU (vkWaitForFences)");
}

void GpuDeformer::Impl::upload(const Buffer& target, const void* data, VkDeviceSize bytes,
                               const std::string& what) {
  auto fill = [&](void* mapped) {
    std::memcpy(mapped, data, bytes);
    std::memset(static_cast<char*>(mapped) + bytes, 0, target.bytes - bytes);
  };
  if (target.mapped != nullptr) {
    fill(target.mapped);
    flush(vk, target);
    return;
  }
  const Buffer staging = make_buffer(vk, target.bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                     Placement::upload, "staging for " + what);
  fill(staging.mapped);
  run_once([&](VkCommandBuffer command) {
    const VkBufferCopy region{0, 0, target.bytes};
    vk.api->vkCmdCopyBuffer(command, staging.get(), target.get(), 1, &region);
  });
}

void GpuDeformer::Impl::run_once(const std::function<void(VkCommandBuffer)>& record) {
  const VkCommandBuffer command = make_command_buffer();
  const DeviceObject<VkFence> fence(vk.device.get(), make_fence(), vk.api->vkDestroyFence);
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vk.api->vkBeginCommandBuffer(command, &begin), "vkBeginCommandBuffer");
  record(command);
  check(vk.api->vkEndCommandBuffer(command), "vkEndCommandBuffer");
  submit_and_wait(command, fence.get());
  vk.api->vkFreeCommandBuffers(vk.device.get(), commands.get(), 1, &command);
}

void GpuDeformer::Impl::make_slot(Slot& slot, int index) {
  const VkDeviceSize bytes = stream_bytes(vertices);
  const std::string name = "frame slot " + std::to_string(index);
  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                     VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                     VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  slot.positions = make_buffer(vk, bytes, storage, outputs_placement(), name + " positions");
  slot.quantized = make_buffer(vk, bytes, storage, outputs_placement(), name + " quantized");
  slot.flags = make_buffer(vk, 16, storage, outputs_placement(), name + " flags");
  if (staged) {
    slot.flags_readback = make_buffer(vk, 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT, Placement::readback,
                                      name + " flags readback");
    slot.positions_readback = make_buffer(vk, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                          Placement::readback, name + " positions readback");
    slot.quantized_readback = make_buffer(vk, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                          Placement::readback, name + " quantized readback");
  }
  // Poison every output, so a vertex no dispatch covers cannot pass for a result.
  for (const Buffer* b :
       {&slot.positions, &slot.quantized, &slot.positions_readback, &slot.quantized_readback}) {
    if (b->mapped != nullptr) {
      poison(*b);
      flush(vk, *b);
    }
  }
  if (staged) {  // device-local memory: the GPU poisons it
    run_once([&](VkCommandBuffer command) {
      for (const Buffer* b : {&slot.positions, &slot.quantized})
        vk.api->vkCmdFillBuffer(command, b->get(), 0, VK_WHOLE_SIZE, kPoison);
    });
  }
  slot.fence = DeviceObject<VkFence>(vk.device.get(), make_fence(), vk.api->vkDestroyFence);
  slot.command = make_command_buffer();
}

void GpuDeformer::Impl::write_descriptors(Slot& slot) {
  const VulkanApi& api = *vk.api;
  std::vector<VkDescriptorSetLayout> layouts;
  for (std::size_t c = 0; c < chunks.size(); ++c) layouts.push_back(deform.set_layout.get());
  if (normals_fit) layouts.push_back(normals.set_layout.get());
  std::vector<VkDescriptorSet> sets(layouts.size());
  VkDescriptorSetAllocateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  info.descriptorPool = descriptors.get();
  info.descriptorSetCount = static_cast<std::uint32_t>(layouts.size());
  info.pSetLayouts = layouts.data();
  check(api.vkAllocateDescriptorSets(vk.device.get(), &info, sets.data()),
        "vkAllocateDescriptorSets");
  slot.deform_sets.assign(sets.begin(), sets.begin() + long(chunks.size()));
  if (normals_fit) slot.normals_set = sets.back();

  std::vector<VkDescriptorBufferInfo> buffers;
  buffers.reserve(chunks.size() * 8 + 5);  // no reallocation: the writes point into it
  std::vector<VkWriteDescriptorSet> writes;
  auto bind = [&](VkDescriptorSet set, std::uint32_t binding, const Buffer& buffer,
                  VkDeviceSize offset, VkDeviceSize range) {
    buffers.push_back({buffer.get(), offset, range});
    VkWriteDescriptorSet write{};
    write.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    write.dstSet = set;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    write.pBufferInfo = &buffers.back();
    writes.push_back(write);
  };
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    // The last chunk's range ends in the padding of its final vec4.
    const VkDeviceSize offset = chunks[c].first * kVertexBytes,
                       range = items_of(chunks[c].count) * kItemBytes;
    bind(slot.deform_sets[c], 0, base, offset, range);
    for (std::uint32_t k = 0; k < kMaxFields; ++k)  // unused fields alias the first
      bind(slot.deform_sets[c], 1 + k, field_buffers[k < fields ? k : 0], offset, range);
    bind(slot.deform_sets[c], 5, slot.positions, offset, range);
    bind(slot.deform_sets[c], 6, slot.quantized, offset, range);
    bind(slot.deform_sets[c], 7, slot.flags, 0, VK_WHOLE_SIZE);
  }
  if (normals_fit) {
    bind(slot.normals_set, 0, slot.positions, 0, VK_WHOLE_SIZE);
    bind(slot.normals_set, 1, indices, 0, VK_WHOLE_SIZE);
    bind(slot.normals_set, 2, triangle_offsets, 0, VK_WHOLE_SIZE);
    bind(slot.normals_set, 3, vertex_triangles, 0, VK_WHOLE_SIZE);
    bind(slot.normals_set, 4, normals_out, 0, VK_WHOLE_SIZE);
  }
  api.vkUpdateDescriptorSets(vk.device.get(), static_cast<std::uint32_t>(writes.size()),
                             writes.data(), 0, nullptr);
}

template <typename Push>
void GpuDeformer::Impl::dispatch_chunk(VkCommandBuffer command, const ComputePipeline& pipeline,
                                       VkDescriptorSet set, Push push, std::uint64_t count) {
  const VulkanApi& api = *vk.api;
  api.vkCmdBindPipeline(command, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.pipeline.get());
  api.vkCmdBindDescriptorSets(command, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout.get(), 0, 1,
                              &set, 0, nullptr);
  const std::uint64_t per_dispatch = std::uint64_t{groups_per_dispatch} * kGroupSize;
  for (std::uint64_t first = 0; first < count; first += per_dispatch) {
    push.count = static_cast<std::uint32_t>(count);
    push.first = static_cast<std::uint32_t>(first);
    api.vkCmdPushConstants(command, pipeline.layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                           sizeof(Push), &push);
    const std::uint64_t left = std::min(per_dispatch, count - first);
    api.vkCmdDispatch(command, static_cast<std::uint32_t>((left + kGroupSize - 1) / kGroupSize), 1,
                      1);
  }
}

namespace {

void barrier(const VulkanApi& api, VkCommandBuffer command, VkPipelineStageFlags from,
             VkAccessFlags written, VkPipelineStageFlags to, VkAccessFlags read) {
  VkMemoryBarrier memory{};
  memory.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  memory.srcAccessMask = written;
  memory.dstAccessMask = read;
  api.vkCmdPipelineBarrier(command, from, to, 0, 1, &memory, 0, nullptr, 0, nullptr);
}

}  // namespace

void GpuDeformer::Impl::record_frame(Slot& slot, std::span<const float> scalars) {
  const VulkanApi& api = *vk.api;
  const VkCommandBuffer command = slot.command;
  check(api.vkResetCommandBuffer(command, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(api.vkBeginCommandBuffer(command, &begin), "vkBeginCommandBuffer");

  // Clear the overflow flag before anything can raise it.
  api.vkCmdFillBuffer(command, slot.flags.get(), 0, VK_WHOLE_SIZE, 0);
  barrier(api, command, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  DeformPush push{0, 0, 0, static_cast<std::uint32_t>(fields), {0, 0, 0, 0},
                  grid.origin_mm[0], grid.origin_mm[1], grid.origin_mm[2], grid.step_mm,
                  1.0 / grid.step_mm};
  std::copy(scalars.begin(), scalars.end(), push.scalars);
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    push.float_count = static_cast<std::uint32_t>(3 * chunks[c].count);
    dispatch_chunk(command, deform, slot.deform_sets[c], push, items_of(chunks[c].count));
  }
  if (staged) {
    barrier(api, command, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
            VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    const VkBufferCopy all{0, 0, slot.positions.bytes};
    api.vkCmdCopyBuffer(command, slot.positions.get(), slot.positions_readback.get(), 1, &all);
    api.vkCmdCopyBuffer(command, slot.quantized.get(), slot.quantized_readback.get(), 1, &all);
    const VkBufferCopy flag{0, 0, slot.flags.bytes};
    api.vkCmdCopyBuffer(command, slot.flags.get(), slot.flags_readback.get(), 1, &flag);
    barrier(api, command, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
            VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  } else {
    barrier(api, command, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
            VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  }
  check(api.vkEndCommandBuffer(command), "vkEndCommandBuffer");
}

void GpuDeformer::Impl::wait_slot(Slot& slot) {
  if (!slot.in_flight) return;
  const VkFence fence = slot.fence.get();
  check(vk.api->vkWaitForFences(vk.device.get(), 1, &fence, VK_TRUE, kFrameTimeoutNs),
        ("waiting for frame " + std::to_string(slot.ticket) + " (vkWaitForFences)").c_str());
  slot.in_flight = false;
  invalidate(vk, staged ? slot.positions_readback : slot.positions);
  invalidate(vk, staged ? slot.quantized_readback : slot.quantized);
  invalidate(vk, staged ? slot.flags_readback : slot.flags);
}

void GpuDeformer::Impl::setup(const Inputs& inputs, DeviceOverrides overrides) {
  // A discrete GPU reads its own memory far faster than the host's.
  staged = vk.info.kind == DeviceKind::discrete || overrides.staged_memory;
  plan_chunks(overrides);
  const std::uint64_t range = vk.info.max_storage_buffer_range;
  normals_fit = triangles > 0 && stream_bytes(vertices) <= range && triangles * 12 <= range;
  deform = make_compute_pipeline(vk, shaders::deform_spirv(), 8, sizeof(DeformPush));
  normals = make_compute_pipeline(vk, shaders::normals_spirv(), 5, sizeof(NormalsPush));

  VkCommandPoolCreateInfo pool{};
  pool.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = vk.queue_family;
  VkCommandPool command_pool = VK_NULL_HANDLE;
  check(vk.api->vkCreateCommandPool(vk.device.get(), &pool, nullptr, &command_pool),
        "vkCreateCommandPool");
  commands =
      DeviceObject<VkCommandPool>(vk.device.get(), command_pool, vk.api->vkDestroyCommandPool);

  const VkDeviceSize bytes = stream_bytes(vertices), data_bytes = vertices * kVertexBytes;
  const VkBufferUsageFlags input_usage =
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  base = make_buffer(vk, bytes, input_usage, inputs_placement(), "base positions");
  upload(base, inputs.base.data(), data_bytes, "base positions");
  for (std::size_t k = 0; k < fields; ++k) {
    const std::string name = "displacement field " + std::to_string(k);
    field_buffers.push_back(make_buffer(vk, bytes, input_usage, inputs_placement(), name));
    upload(field_buffers.back(), inputs.fields[k].data(), data_bytes, name);
  }
  if (normals_fit) {
    // Vertex -> triangles in compressed rows, for the normals gather.
    std::vector<std::uint32_t> offsets(vertices + 1, 0), around(inputs.indices.size());
    for (std::uint32_t v : inputs.indices) ++offsets[v + 1];
    for (std::size_t v = 0; v < vertices; ++v) offsets[v + 1] += offsets[v];
    std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    for (std::size_t i = 0; i < inputs.indices.size(); ++i)
      around[cursor[inputs.indices[i]]++] = static_cast<std::uint32_t>(i / 3);
    const VkDeviceSize index_bytes = inputs.indices.size_bytes();
    indices = make_buffer(vk, index_bytes, input_usage, inputs_placement(), "triangle indices");
    upload(indices, inputs.indices.data(), index_bytes, "triangle indices");
    triangle_offsets = make_buffer(vk, offsets.size() * 4, input_usage, inputs_placement(),
                                   "vertex triangle offsets");
    upload(triangle_offsets, offsets.data(), offsets.size() * 4, "vertex triangle offsets");
    vertex_triangles =
        make_buffer(vk, around.size() * 4, input_usage, inputs_placement(), "vertex triangles");
    upload(vertex_triangles, around.data(), around.size() * 4, "vertex triangles");
    const VkBufferUsageFlags out =
        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    normals_out = make_buffer(vk, bytes, out, outputs_placement(), "normals");
    if (staged)
      normals_readback = make_buffer(vk, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                     Placement::readback, "normals readback");
    normals_fence = DeviceObject<VkFence>(vk.device.get(), make_fence(), vk.api->vkDestroyFence);
    normals_command = make_command_buffer();
  }

  const auto sets_per_slot = static_cast<std::uint32_t>(chunks.size() + (normals_fit ? 1 : 0));
  const auto buffers_per_slot = static_cast<std::uint32_t>(8 * chunks.size() + 5);
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * buffers_per_slot};
  VkDescriptorPoolCreateInfo descriptor_pool{};
  descriptor_pool.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  descriptor_pool.maxSets = 2 * sets_per_slot;
  descriptor_pool.poolSizeCount = 1;
  descriptor_pool.pPoolSizes = &size;
  VkDescriptorPool handle = VK_NULL_HANDLE;
  check(vk.api->vkCreateDescriptorPool(vk.device.get(), &descriptor_pool, nullptr, &handle),
        "vkCreateDescriptorPool");
  descriptors =
      DeviceObject<VkDescriptorPool>(vk.device.get(), handle, vk.api->vkDestroyDescriptorPool);
  for (int i = 0; i < 2; ++i) {
    make_slot(slots[i], i);
    write_descriptors(slots[i]);
  }
}

Result<std::unique_ptr<GpuDeformer>> GpuDeformer::create(std::shared_ptr<Context> context,
                                                         const Inputs& inputs,
                                                         const codec::Grid& grid,
                                                         DeviceOverrides overrides) {
  if (!context) return invalid_argument("GPU deformer: no Vulkan context");
  if (inputs.base.empty() || inputs.base.size() % 3 != 0)
    return invalid_argument("GPU deformer: base positions must be a non-empty list of xyz triples");
  if (inputs.fields.empty() || inputs.fields.size() > kMaxFields)
    return invalid_argument("GPU deformer: needs 1 to 4 displacement fields, got " +
                            std::to_string(inputs.fields.size()));
  for (std::size_t k = 0; k < inputs.fields.size(); ++k)
    if (inputs.fields[k].size() != inputs.base.size())
      return invalid_argument("GPU deformer: field " + std::to_string(k) +
                              " has a different length from the base positions");
  const bool finite_origin = std::all_of(grid.origin_mm.begin(), grid.origin_mm.end(),
                                         [](double o) { return std::isfinite(o); });
  if (!(grid.step_mm > 0.0) || !std::isfinite(grid.step_mm) || !finite_origin)
    return invalid_argument("GPU deformer: the grid needs a finite origin and a positive step");
  if (!context->device().float64)
    return Error{Error::Code::unsupported,
                 "GPU deformer: " + context->device().name +
                     " lacks shaderFloat64, which exact quantization needs"};
  const std::size_t vertices = inputs.base.size() / 3;
  if (vertices > std::size_t{1} << 31)
    return invalid_argument("GPU deformer: more than 2^31 vertices");
  if (inputs.indices.size() % 3 != 0)
    return invalid_argument("GPU deformer: triangle indices must come in threes");
  for (std::uint32_t i : inputs.indices)
    if (i >= vertices) return invalid_argument("GPU deformer: a triangle index is out of range");

  auto impl = std::make_unique<Impl>(std::move(context));
  impl->vertices = vertices;
  impl->fields = inputs.fields.size();
  impl->triangles = inputs.indices.size() / 3;
  impl->grid = grid;
  try {
    impl->setup(inputs, overrides);
  } catch (const VulkanError& e) {
    return to_error(e);
  }
  return std::unique_ptr<GpuDeformer>(new GpuDeformer(std::move(impl)));
}

GpuDeformer::GpuDeformer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpuDeformer::~GpuDeformer() = default;
std::size_t GpuDeformer::vertex_count() const { return impl_->vertices; }
std::size_t GpuDeformer::field_count() const { return impl_->fields; }
std::size_t GpuDeformer::chunk_count() const { return impl_->chunks.size(); }
bool GpuDeformer::staged_memory() const { return impl_->staged; }
std::size_t GpuDeformer::dispatches_per_frame() const {
  const std::uint64_t per_dispatch = std::uint64_t{impl_->groups_per_dispatch} * kGroupSize;
  std::size_t total = 0;
  for (const Chunk& c : impl_->chunks) total += (items_of(c.count) + per_dispatch - 1) / per_dispatch;
  return total;
}

Result<std::uint64_t> GpuDeformer::submit(std::span<const float> scalars) {
  if (scalars.size() != impl_->fields)
    return invalid_argument("GPU deformer: expected " + std::to_string(impl_->fields) +
                            " scalars, got " + std::to_string(scalars.size()));
  for (float s : scalars)
    if (!std::isfinite(s)) return invalid_argument("GPU deformer: a scalar is not finite");
  const std::uint64_t ticket = impl_->next_ticket;
  Impl::Slot& slot = impl_->slots[ticket % 2];
  try {
    impl_->wait_slot(slot);  // the frame two before this one
    impl_->record_frame(slot, scalars);
    const VkFence fence = slot.fence.get();
    check(impl_->vk.api->vkResetFences(impl_->vk.device.get(), 1, &fence), "vkResetFences");
    VkSubmitInfo submit{};
    submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &slot.command;
    check(impl_->vk.api->vkQueueSubmit(impl_->vk.queue, 1, &submit, fence), "vkQueueSubmit");
  } catch (const VulkanError& e) {
    return to_error(e);
  }
  slot.ticket = ticket;
  slot.in_flight = true;
  ++impl_->next_ticket;
  return ticket;
}

Result<GpuDeformer::Frame> GpuDeformer::wait(std::uint64_t ticket) {
  Impl::Slot& slot = impl_->slots[ticket % 2];
  if (ticket == 0 || slot.ticket != ticket)
    return invalid_argument("GPU deformer: frame " + std::to_string(ticket) +
                            (ticket >= impl_->next_ticket
                                 ? " was never submitted"
                                 : " has expired: its buffers hold a newer frame"));
  try {
    impl_->wait_slot(slot);
  } catch (const VulkanError& e) {
    return to_error(e);
  }
  const Buffer& positions = impl_->staged ? slot.positions_readback : slot.positions;
  const Buffer& quantized = impl_->staged ? slot.quantized_readback : slot.quantized;
  const Buffer& flags = impl_->staged ? slot.flags_readback : slot.flags;
  if (*static_cast<const std::uint32_t*>(flags.mapped) != 0)
    return invalid_argument("GPU deformer: frame " + std::to_string(ticket) +
                            " has a position outside the int32 quantization grid");
  const std::size_t values = impl_->vertices * 3;
  return Frame{{static_cast<const float*>(positions.mapped), values},
               {static_cast<const std::int32_t*>(quantized.mapped), values}};
}

Status GpuDeformer::normals(std::uint64_t ticket, std::span<float> out) {
  Impl& impl = *impl_;
  if (impl.triangles == 0)
    return invalid_argument("GPU deformer: normals need the triangles, and none were given");
  if (out.size() != impl.vertices * 3)
    return invalid_argument("GPU deformer: the normals buffer must hold 3 floats per vertex");
  const std::uint64_t range = impl.vk.info.max_storage_buffer_range;
  if (!impl.normals_fit)
    return Error{Error::Code::unsupported,
                 "GPU deformer: normals need the whole mesh in one storage binding (" +
                     std::to_string(range >> 20) + " MiB on " + impl.vk.info.name +
                     "); compute them on the CPU"};
  auto frame = wait(ticket);
  if (!frame) return frame.error();
  Impl::Slot& slot = impl.slots[ticket % 2];
  const VulkanApi& api = *impl.vk.api;
  try {
    const VkCommandBuffer command = impl.normals_command;
    check(api.vkResetCommandBuffer(command, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo begin{};
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(api.vkBeginCommandBuffer(command, &begin), "vkBeginCommandBuffer");
    // The frame's submission wrote the positions; make them visible to this one.
    barrier(api, command, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    impl.dispatch_chunk(command, impl.normals, slot.normals_set, NormalsPush{0, 0}, impl.vertices);
    if (impl.staged) {
      barrier(api, command, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
              VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
      const VkBufferCopy all{0, 0, impl.normals_out.bytes};
      api.vkCmdCopyBuffer(command, impl.normals_out.get(), impl.normals_readback.get(), 1, &all);
    }
    barrier(api, command, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT,
            VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    check(api.vkEndCommandBuffer(command), "vkEndCommandBuffer");
    impl.submit_and_wait(command, impl.normals_fence.get());
    const Buffer& result = impl.staged ? impl.normals_readback : impl.normals_out;
    invalidate(impl.vk, result);
    std::memcpy(out.data(), result.mapped, out.size_bytes());
  } catch (const VulkanError& e) {
    return to_error(e);
  }
  return Ok{};
}

}  // namespace lungstream::vulkan
