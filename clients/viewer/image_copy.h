// Copying the offscreen target's colour image into an image someone else
// presents (a window's swapchain, an OpenXR swapchain): layout transitions and
// a blit, which converts RGBA to the target's format and scales to its size.
#pragma once

#include "command_recorder.h"

namespace lungstream::viewer {

// Records a colour image's layout change, the transfers before and after it done.
void transition(VkCommandBuffer commands, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src,
                VkAccessFlags dst);
// Records the blit of `source` (TRANSFER_SRC_OPTIMAL) over the whole of `target` (TRANSFER_DST_OPTIMAL).
void record_blit(VkCommandBuffer commands, VkImage source, VkExtent2D source_extent, VkImage target,
                 VkExtent2D target_extent);

// One copy at a time, submitted and waited for: the target's old contents
// are discarded, and it is left in `target_layout`. Throws on a Vulkan failure.
class ImageCopier {
 public:
  explicit ImageCopier(const VulkanContext& context);
  void copy(VkImage source, VkExtent2D source_extent, VkImage target, VkExtent2D target_extent,
            VkImageLayout target_layout);

 private:
  CommandRecorder commands_;
};

}  // namespace lungstream::viewer
