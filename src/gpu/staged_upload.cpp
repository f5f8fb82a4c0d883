#include "staged_upload.hpp"

#include <algorithm>
#include <cstring>

namespace vkiso::gpu {

StagedUpload::StagedUpload(Context& context, VkDeviceSize piece_bytes)
    : context_(context), piece_bytes_(std::max<VkDeviceSize>(piece_bytes, 1)) {}

StagedUpload::~StagedUpload() {
    for (std::size_t s = 0; s < 2; ++s)
        if (in_flight_[s]) {
            const VkFence fence = fence_[s].get();
            vkWaitForFences(context_.device(), 1, &fence, VK_TRUE, UINT64_MAX);  // nothing to report from a destructor
        }
}

void StagedUpload::wait(int slot) {
    const std::size_t s = std::size_t(slot);
    if (!in_flight_[s]) return;
    const VkFence fence = fence_[s].get();
    VKISO_VK_CHECK(vkWaitForFences(context_.device(), 1, &fence, VK_TRUE, UINT64_MAX));
    in_flight_[s] = false;
}

void StagedUpload::copy(const Buffer& dst, const void* src, VkDeviceSize bytes) {
    if (bytes == 0) return;
    const VkDevice device = context_.device();
    if (!pool_) {
        auto ci = vk_struct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
        // Each piece's command buffer is recorded again for the next piece in its slot.
        ci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT | VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        ci.queueFamilyIndex = context_.queue_family();
        VkCommandPool pool = VK_NULL_HANDLE;
        VKISO_VK_CHECK(vkCreateCommandPool(device, &ci, nullptr, &pool));
        pool_ = CommandPool(device, pool);
        auto ai = vk_struct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
        ai.commandPool = pool;
        ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        ai.commandBufferCount = 2;
        VKISO_VK_CHECK(vkAllocateCommandBuffers(device, &ai, cmd_.data()));
        for (Fence& f : fence_) {
            auto fci = vk_struct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
            VkFence fence = VK_NULL_HANDLE;
            VKISO_VK_CHECK(vkCreateFence(device, &fci, nullptr, &fence));
            f = Fence(device, fence);
        }
    }
    const VkDeviceSize piece = std::min(piece_bytes_, bytes);
    for (Buffer& b : staging_)
        if (!b.handle() || b.size() < piece) {
            b = {};
            b = Buffer(context_, piece, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::upload);
        }
    const auto* from = static_cast<const unsigned char*>(src);
    int slot = 0;
    for (VkDeviceSize at = 0; at < bytes; at += piece, slot ^= 1) {
        const std::size_t s = std::size_t(slot);
        const VkDeviceSize n = std::min(piece, bytes - at);
        wait(slot);  // the copy two pieces back read this staging buffer
        std::memcpy(staging_[s].data(), from + at, n);
        const VkCommandBuffer cmd = cmd_[s];
        VKISO_VK_CHECK(vkResetCommandBuffer(cmd, 0));
        auto bi = vk_struct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
        bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        VKISO_VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
        // After the passes of earlier submissions that read or wrote dst.
        auto mb = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
        mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
        const VkBufferCopy region{0, at, n};
        vkCmdCopyBuffer(cmd, staging_[s].handle(), dst.handle(), 1, &region);
        VKISO_VK_CHECK(vkEndCommandBuffer(cmd));
        auto si = vk_struct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
        si.commandBufferCount = 1;
        si.pCommandBuffers = &cmd;
        const VkFence fence = fence_[s].get();
        VKISO_VK_CHECK(vkResetFences(device, 1, &fence));
        VKISO_VK_CHECK(vkQueueSubmit(context_.queue(), 1, &si, fence));
        in_flight_[s] = true;
    }
    wait(0), wait(1);
}

void StagedUpload::release() {
    wait(0), wait(1);
    staging_[0] = {}, staging_[1] = {};
}

}  // namespace vkiso::gpu
