#include "buffer.hpp"

#include "vk_check.hpp"

#include <string>
#include <utility>

namespace vkiso::gpu {

Buffer::Buffer(Context& context, VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryUse use) : context_(&context) {
    const VkDevice device = context.device();
    size_ = bytes < 16 ? 16 : bytes;  // no zero-sized buffers
    try {
        auto ci = vk_struct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
        ci.size = size_;
        ci.usage = usage;
        ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
        VKISO_VK_CHECK(vkCreateBuffer(device, &ci, nullptr, &buffer_));
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(device, buffer_, &req);
        const MemoryChoice memory = context.memory_type(req.memoryTypeBits, use);
        context.reserve_memory(req.size);
        reserved_ = req.size;
        auto ai = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
        ai.allocationSize = req.size;
        ai.memoryTypeIndex = memory.type;
        const VkResult r = vkAllocateMemory(device, &ai, nullptr, &memory_);
        if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
            throw OutOfDeviceMemory("device '" + context.info().name + "' could not allocate " +
                                    std::to_string(req.size) + " bytes (" + result_name(r) + ")");
        VKISO_VK_CHECK(r);
        VKISO_VK_CHECK(vkBindBufferMemory(device, buffer_, memory_, 0));
        coherent_ = memory.coherent;
        if (memory.mappable) VKISO_VK_CHECK(vkMapMemory(device, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
    } catch (...) {
        release();
        throw;
    }
}

Buffer::~Buffer() { release(); }

void Buffer::invalidate() const {
    if (coherent_ || !mapped_) return;
    auto range = vk_struct<VkMappedMemoryRange>(VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE);
    range.memory = memory_;
    range.size = VK_WHOLE_SIZE;
    VKISO_VK_CHECK(vkInvalidateMappedMemoryRanges(context_->device(), 1, &range));
}

void Buffer::release() {
    if (!context_) return;
    const VkDevice device = context_->device();
    if (mapped_) vkUnmapMemory(device, memory_);
    if (buffer_) vkDestroyBuffer(device, buffer_, nullptr);
    if (memory_) vkFreeMemory(device, memory_, nullptr);
    context_->release_memory(reserved_);
    context_ = nullptr;
    mapped_ = nullptr;
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    size_ = reserved_ = 0;
}

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        release();
        context_ = std::exchange(o.context_, nullptr);
        buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        size_ = std::exchange(o.size_, 0);
        reserved_ = std::exchange(o.reserved_, 0);
        mapped_ = std::exchange(o.mapped_, nullptr);
        coherent_ = std::exchange(o.coherent_, true);
    }
    return *this;
}

}  // namespace vkiso::gpu
