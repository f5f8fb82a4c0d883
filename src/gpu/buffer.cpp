#include "buffer.hpp"

#include "vk_check.hpp"

#include <utility>

namespace vkiso::gpu {

Buffer::Buffer(Context& context, VkDeviceSize bytes, VkBufferUsageFlags usage) : device_(context.device()) {
    size_ = bytes < 16 ? 16 : bytes;  // no zero-sized buffers
    try {
        auto ci = vk_struct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
        ci.size = size_;
        ci.usage = usage;
        ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
        VKISO_VK_CHECK(vkCreateBuffer(device_, &ci, nullptr, &buffer_));
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(device_, buffer_, &req);
        auto ai = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
        ai.allocationSize = req.size;
        ai.memoryTypeIndex = context.memory_type(req.memoryTypeBits);
        VKISO_VK_CHECK(vkAllocateMemory(device_, &ai, nullptr, &memory_));
        VKISO_VK_CHECK(vkBindBufferMemory(device_, buffer_, memory_, 0));
        VKISO_VK_CHECK(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
    } catch (...) {
        release();
        throw;
    }
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
    if (!device_) return;
    if (mapped_) vkUnmapMemory(device_, memory_);
    if (buffer_) vkDestroyBuffer(device_, buffer_, nullptr);
    if (memory_) vkFreeMemory(device_, memory_, nullptr);
    mapped_ = nullptr;
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    size_ = 0;
}

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        release();
        device_ = std::exchange(o.device_, VK_NULL_HANDLE);
        buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        size_ = std::exchange(o.size_, 0);
        mapped_ = std::exchange(o.mapped_, nullptr);
    }
    return *this;
}

}  // namespace vkiso::gpu
