#include "swapchain.h"

#include <algorithm>
#include <stdexcept>

#include "image_copy.h"

namespace lungstream::viewer {

Swapchain::Swapchain(const VulkanContext& context, VkSurfaceKHR surface, VkExtent2D extent)
    : context_(context), commands_(context) {
  VkBool32 supported = VK_FALSE;
  vk_check(vkGetPhysicalDeviceSurfaceSupportKHR(context.physical_device(), context.queue_family(), surface, &supported),
           "vkGetPhysicalDeviceSurfaceSupportKHR");
  if (!supported) throw std::runtime_error(context.device_name() + " cannot present to this window");
  VkSurfaceCapabilitiesKHR caps;
  vk_check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context.physical_device(), surface, &caps),
           "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
  std::uint32_t count = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(context.physical_device(), surface, &count, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(count);
  vkGetPhysicalDeviceSurfaceFormatsKHR(context.physical_device(), surface, &count, formats.data());
  if (formats.empty()) throw std::runtime_error("the window offers no surface format");
  format_ = formats[0].format;
  VkColorSpaceKHR colour_space = formats[0].colorSpace;
  for (const VkSurfaceFormatKHR& f : formats)
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
      format_ = f.format;
      colour_space = f.colorSpace;
    }
  extent_ = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : extent;
  extent_.width = std::clamp(extent_.width, caps.minImageExtent.width, caps.maxImageExtent.width);
  extent_.height = std::clamp(extent_.height, caps.minImageExtent.height, caps.maxImageExtent.height);
  VkSwapchainCreateInfoKHR info{};
  info.sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR;
  info.surface = surface;
  info.minImageCount = std::max(caps.minImageCount, 2u);
  if (caps.maxImageCount > 0) info.minImageCount = std::min(info.minImageCount, caps.maxImageCount);
  info.imageFormat = format_;
  info.imageColorSpace = colour_space;
  info.imageExtent = extent_;
  info.imageArrayLayers = 1;
  info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  info.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // every Vulkan implementation has it
  info.clipped = VK_TRUE;
  vk_check(vkCreateSwapchainKHR(context.device(), &info, nullptr, &swapchain_), "vkCreateSwapchainKHR");
  vkGetSwapchainImagesKHR(context.device(), swapchain_, &count, nullptr);
  images_.resize(count);
  vkGetSwapchainImagesKHR(context.device(), swapchain_, &count, images_.data());

  VkSemaphoreCreateInfo semaphore{};
  semaphore.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
  vk_check(vkCreateSemaphore(context.device(), &semaphore, nullptr, &acquired_), "vkCreateSemaphore");
  vk_check(vkCreateSemaphore(context.device(), &semaphore, nullptr, &copied_), "vkCreateSemaphore");
  readback_ = GpuBuffer(context, VkDeviceSize(extent_.width) * extent_.height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
}

Swapchain::~Swapchain() {
  vkDeviceWaitIdle(context_.device());
  vkDestroySemaphore(context_.device(), copied_, nullptr);
  vkDestroySemaphore(context_.device(), acquired_, nullptr);
  vkDestroySwapchainKHR(context_.device(), swapchain_, nullptr);
}

bool Swapchain::present(VkImage source, VkExtent2D source_extent, std::vector<std::uint8_t>* screenshot) {
  std::uint32_t index = 0;
  VkResult acquired = vkAcquireNextImageKHR(context_.device(), swapchain_, UINT64_MAX, acquired_, VK_NULL_HANDLE, &index);
  if (acquired == VK_ERROR_OUT_OF_DATE_KHR) return false;
  if (acquired != VK_SUBOPTIMAL_KHR) vk_check(acquired, "vkAcquireNextImageKHR");
  const VkImage target = images_[index];

  const VkCommandBuffer commands = commands_.begin();
  transition(commands, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
             VK_ACCESS_TRANSFER_WRITE_BIT);
  record_blit(commands, source, source_extent, target, extent_);
  if (screenshot != nullptr) {
    transition(commands, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
               VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(commands, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.get(), 1, &region);
    transition(commands, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
               VK_ACCESS_TRANSFER_READ_BIT, 0);
  } else {
    transition(commands, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
               VK_ACCESS_TRANSFER_WRITE_BIT, 0);
  }
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSubmitInfo submit{};
  submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  submit.waitSemaphoreCount = 1;
  submit.pWaitSemaphores = &acquired_;
  submit.pWaitDstStageMask = &wait_stage;
  submit.signalSemaphoreCount = 1;
  submit.pSignalSemaphores = &copied_;
  commands_.submit(submit);
  VkPresentInfoKHR present{};
  present.sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR;
  present.waitSemaphoreCount = 1;
  present.pWaitSemaphores = &copied_;
  present.swapchainCount = 1;
  present.pSwapchains = &swapchain_;
  present.pImageIndices = &index;
  const VkResult presented = vkQueuePresentKHR(context_.queue(), &present);
  commands_.wait();
  if (screenshot != nullptr) {
    const auto* bgra = static_cast<const std::uint8_t*>(readback_.mapped());
    screenshot->assign(bgra, bgra + readback_.size());
    if (format_ == VK_FORMAT_B8G8R8A8_UNORM || format_ == VK_FORMAT_B8G8R8A8_SRGB)
      for (std::size_t i = 0; i + 3 < screenshot->size(); i += 4) std::swap((*screenshot)[i], (*screenshot)[i + 2]);
    for (std::size_t i = 3; i < screenshot->size(); i += 4) (*screenshot)[i] = 255;
  }
  if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR || acquired == VK_SUBOPTIMAL_KHR)
    return false;
  vk_check(presented, "vkQueuePresentKHR");
  return true;
}

}  // namespace lungstream::viewer
