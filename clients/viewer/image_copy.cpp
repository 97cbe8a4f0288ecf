#include "image_copy.h"

#include <algorithm>

namespace lungstream::viewer {

void transition(VkCommandBuffer commands, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src,
                VkAccessFlags dst) {
  VkImageMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
  barrier.srcAccessMask = src;
  barrier.dstAccessMask = dst;
  barrier.oldLayout = from;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image;
  barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(commands, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr, 0, nullptr,
                       1, &barrier);
}

void record_blit(VkCommandBuffer commands, VkImage source, VkExtent2D source_extent, VkImage target,
                 VkExtent2D target_extent) {
  VkImageBlit blit{};
  blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.srcOffsets[1] = {std::int32_t(source_extent.width), std::int32_t(source_extent.height), 1};
  blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.dstOffsets[1] = {std::int32_t(target_extent.width), std::int32_t(target_extent.height), 1};
  vkCmdBlitImage(commands, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 1, &blit, VK_FILTER_LINEAR);
}

ImageCopier::ImageCopier(const VulkanContext& context) : commands_(context) {}

void ImageCopier::copy(VkImage source, VkExtent2D source_extent, VkImage target, VkExtent2D target_extent,
                       VkImageLayout target_layout, CopyPixels how) {
  const VkCommandBuffer commands = commands_.begin();
  transition(commands, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
             VK_ACCESS_TRANSFER_WRITE_BIT);
  if (how == CopyPixels::bytes) {
    VkImageCopy region{};
    region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.extent = {std::min(source_extent.width, target_extent.width),
                     std::min(source_extent.height, target_extent.height), 1};
    vkCmdCopyImage(commands, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                   1, &region);
  } else {
    record_blit(commands, source, source_extent, target, target_extent);
  }
  transition(commands, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, target_layout, VK_ACCESS_TRANSFER_WRITE_BIT, 0);
  commands_.submit();
  commands_.wait();
}

}  // namespace lungstream::viewer
