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

// How the pixels go over: converted by a blit (to the target's format and
// size, as linear values), or their bytes copied as they are (a target of the
// same size and byte order: into an sRGB image, the values the PNGs hold are
// then shown as the PNGs show them).
enum class CopyPixels { convert, bytes };

// One copy at a time, submitted and waited for: the target's old contents
// are discarded, and it is left in `target_layout`. Throws on a Vulkan failure.
class ImageCopier {
 public:
  explicit ImageCopier(const VulkanContext& context);
  void copy(VkImage source, VkExtent2D source_extent, VkImage target, VkExtent2D target_extent,
            VkImageLayout target_layout, CopyPixels how);

 private:
  CommandRecorder commands_;
};

}  // namespace lungstream::viewer
