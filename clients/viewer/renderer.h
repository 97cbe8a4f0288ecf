// Draws the lung into an offscreen target for one eye and reads the pixels
// back: one command buffer, one fence, one frame at a time.
#pragma once

#include "command_recorder.h"
#include "mesh_buffers.h"
#include "mesh_pipeline.h"

namespace lungstream::viewer {

class Renderer {
 public:
  // Throws on a Vulkan failure.
  Renderer(const VulkanContext& context, bool translucent);
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderPass& render_pass() const { return pass_; }
  // Records and submits the draw of `mesh` into `target` with its readback.
  // Returns once the fence signalled, so target.rgba()/depth() hold the
  // frame. `on_submit` runs right after vkQueueSubmit (the stats' instant).
  // Throws on a Vulkan failure (a lost device).
  template <typename OnSubmit>
  void render(const OffscreenTarget& target, const MeshBuffers& mesh, const ViewConstants& view, OnSubmit on_submit) {
    record(target, mesh, view);
    submit();
    on_submit();
    wait();
  }

 private:
  void record(const OffscreenTarget& target, const MeshBuffers& mesh, const ViewConstants& view);
  void submit() { commands_.submit(); }
  void wait() { commands_.wait(); }

  RenderPass pass_;
  MeshPipeline pipeline_;
  CommandRecorder commands_;
};

}  // namespace lungstream::viewer
