// A Vulkan buffer with its own memory, of the type its use asks for
// (Context::memory_type): working buffers are device-local, staging buffers
// host-visible. Host-visible memory is mapped for the buffer's lifetime.
#pragma once

#include "context.hpp"

#include <cstddef>

namespace vkiso::gpu {

class Buffer {
public:
    Buffer() = default;
    // Throws OutOfDeviceMemory when the device (or the context's budget)
    // cannot hold it, vkiso::Error for any other failure.
    Buffer(Context& context, VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryUse use = MemoryUse::working);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    // The mapping, or null where the memory is not host-visible.
    void* data() const { return mapped_; }
    template <class T>
    T* as() const { return static_cast<T*>(mapped_); }
    // Makes the device's writes visible to the host's reads of the mapping
    // (after a barrier to VK_ACCESS_HOST_READ_BIT and the fence); nothing to
    // do for coherent memory.
    void invalidate() const;

private:
    void release();
    Context* context_ = nullptr;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0, reserved_ = 0;
    void* mapped_ = nullptr;
    bool coherent_ = true;
};

}  // namespace vkiso::gpu
