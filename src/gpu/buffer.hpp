// A storage buffer in host-visible, coherent memory, mapped for its lifetime.
// On lavapipe that memory is the only kind there is; on a discrete GPU it is
// device-local where the device offers such a type (resizable BAR), else
// system memory the GPU reads over the bus.
#pragma once

#include "context.hpp"

#include <cstddef>

namespace vkiso::gpu {

class Buffer {
public:
    Buffer() = default;
    // Throws VulkanError if the allocation fails.
    Buffer(Context& context, VkDeviceSize bytes, VkBufferUsageFlags usage);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    void* data() const { return mapped_; }
    template <class T>
    T* as() const { return static_cast<T*>(mapped_); }

private:
    void release();
    VkDevice device_ = VK_NULL_HANDLE;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
};

}  // namespace vkiso::gpu
