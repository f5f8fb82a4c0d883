// Host memory into a device-local buffer through two staging buffers in
// turn (issue 31's part 2): while the device copies one piece, the host
// writes the next into the other, so an upload takes about the longer of
// the host's copy and the device's, not their sum, and the staging memory
// held is two pieces, not the whole upload (a slab's samples on a discrete
// GPU may be gigabytes).
#pragma once

#include "vulkan.hpp"

#include <vkiso/gpu.hpp>

#include <array>
#include <cstdint>

namespace vkiso::gpu {

class StagedUpload {
public:
    // Pieces of at most `piece_bytes`; nothing is allocated until the first copy.
    static constexpr VkDeviceSize kDefaultPieceBytes = VkDeviceSize(16) << 20;
    explicit StagedUpload(Context& context, VkDeviceSize piece_bytes = kDefaultPieceBytes);
    ~StagedUpload();  // waits for copies in flight (an error left them so)
    StagedUpload(const StagedUpload&) = delete;
    StagedUpload& operator=(const StagedUpload&) = delete;

    // [src, src + bytes) into the start of `dst` (a transfer destination),
    // in submissions of its own on the context's queue, done when this
    // returns. A later submission reads it after a barrier from
    // VK_PIPELINE_STAGE_TRANSFER_BIT's writes, as after any transfer before it.
    void copy(const Buffer& dst, const void* src, VkDeviceSize bytes);

    // Pieces of at most `bytes` from the next copy on; 0: the default (tests).
    void set_piece_bytes(VkDeviceSize bytes) { piece_bytes_ = bytes ? bytes : kDefaultPieceBytes; }

    // Frees the staging buffers (until the next copy).
    void release();

private:
    void wait(int slot);

    Context& context_;
    VkDeviceSize piece_bytes_;
    CommandPool pool_;
    std::array<VkCommandBuffer, 2> cmd_{};
    std::array<Fence, 2> fence_;
    std::array<bool, 2> in_flight_{};
    std::array<Buffer, 2> staging_;
};

}  // namespace vkiso::gpu
