// A Vulkan buffer with its own memory, of the type its use asks for
// (Context::memory_type): working buffers are device-local, staging buffers
// host-visible. Host-visible memory is mapped for the buffer's lifetime. On a
// CPU device a large working buffer's memory may be host pages vkiso maps
// itself and imports (huge pages: Buffer's constructor says why).
#pragma once

#include <vkiso/gpu.hpp>
#include "handle.hpp"

#include <cstddef>
#include <optional>

namespace vkiso::vk {

// How a working buffer is first written, which decides whether a CPU
// device's buffer is worth huge pages (Buffer's constructor): in full
// (dense), or only from its start up to a count the device finds (sparse:
// there a huge page would cost 2 MiB of memory for a few bytes).
enum class FirstTouch { dense, sparse };

class Buffer {
public:
    Buffer() = default;
    // Throws gpu::OutOfDeviceMemory when the device (or the context's budget)
    // cannot hold it, vkiso::Error for any other failure.
    Buffer(gpu::Context& context, VkDeviceSize bytes, VkBufferUsageFlags usage, gpu::MemoryUse use = gpu::MemoryUse::working,
           FirstTouch touch = FirstTouch::dense);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    // A buffer over the host memory [data, data + bytes), in place, for
    // shaders to read: the whole pages around it (offset() says where data
    // starts), so the memory must outlive the buffer. Empty where the
    // context cannot import host memory (Context::host_import_alignment) or
    // the device refuses this range; the caller then copies instead.
    static Buffer import_host(gpu::Context& context, const void* data, VkDeviceSize bytes, VkBufferUsageFlags usage);

    VkBuffer handle() const { return buffer_; }
    // Where the imported data starts in the buffer, in bytes (0 otherwise).
    VkDeviceSize offset() const { return offset_; }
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
    // A buffer of `buffer_bytes` bound to memory imported from the host's
    // `pages` (`bytes`, a multiple of Context::host_import_alignment, at
    // least buffer_bytes). With a use, memory of the
    // type that use prefers, counted against the context's budget and
    // mapped at `pages`; without, of any type the pages can be, for
    // shaders alone. Empty where the device refuses.
    static Buffer import_pages(gpu::Context& context, void* pages, VkDeviceSize bytes, VkDeviceSize buffer_bytes,
                               VkBufferUsageFlags usage, std::optional<gpu::MemoryUse> use);
    void release();
    gpu::Context* context_ = nullptr;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0, reserved_ = 0, offset_ = 0;
    void* mapped_ = nullptr;
    void* own_pages_ = nullptr;  // host pages this buffer mapped for its memory, unmapped with it
    VkDeviceSize own_bytes_ = 0;
    bool coherent_ = true;
};

// A texel view of the first `bytes` of `buffer`, in `format`.
BufferView make_view(VkDevice device, VkBuffer buffer, VkFormat format, VkDeviceSize bytes);
// The most elements a texel view may hold on the context's device: its
// maxTexelBufferElements, and no more than the shaders' int indices reach.
std::uint64_t texel_elements(const gpu::Context& context);

}  // namespace vkiso::vk
