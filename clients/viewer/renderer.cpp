#include "renderer.h"

#include <array>
#include <cstdint>

namespace lungstream::viewer {

Renderer::Renderer(const VulkanContext& context, bool translucent)
    : pass_(context), pipeline_(context, pass_.get(), translucent), commands_(context) {}

void Renderer::record(const OffscreenTarget& target, const MeshBuffers& mesh, const ViewConstants& view) {
  const VkCommandBuffer commands = commands_.begin();
  std::array<VkClearValue, 2> clear{};
  clear[0].color = {{0.0f, 0.0f, 0.0f, 1.0f}};  // black: what an optical see-through headset shows as clear
  clear[1].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo pass{};
  pass.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
  pass.renderPass = pass_.get();
  pass.framebuffer = target.framebuffer();
  pass.renderArea = {{0, 0}, target.extent()};
  pass.clearValueCount = std::uint32_t(clear.size());
  pass.pClearValues = clear.data();
  vkCmdBeginRenderPass(commands, &pass, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0, 0, float(target.extent().width), float(target.extent().height), 0, 1};
  const VkRect2D scissor{{0, 0}, target.extent()};
  vkCmdSetViewport(commands, 0, 1, &viewport);
  vkCmdSetScissor(commands, 0, 1, &scissor);
  if (mesh.index_count() > 0) {
    vkCmdBindPipeline(commands, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_.get());
    vkCmdPushConstants(commands, pipeline_.layout(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(ViewConstants), &view);
    mesh.record_bind(commands);
    vkCmdDrawIndexed(commands, mesh.index_count(), 1, 0, 0, 0);
  }
  vkCmdEndRenderPass(commands);
  target.record_readback(commands);
}

}  // namespace lungstream::viewer
