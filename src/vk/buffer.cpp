#include "buffer.hpp"

#include "check.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include <core/host_pages.hpp>

namespace vkiso::vk {

Buffer::Buffer(gpu::Context& context, VkDeviceSize bytes, VkBufferUsageFlags usage, gpu::MemoryUse use, FirstTouch touch)
    : context_(&context) {
    const VkDevice device = context.device();
    size_ = bytes < 16 ? 16 : bytes;  // no zero-sized buffers
    // A CPU device's memory is the host's, and its first touch faults in
    // every 4 KiB page: on a VM that costs about 11 us a page, more than
    // the passes themselves on a sparse surface in a fresh process (20 ms
    // of a 256^3 sphere's 70). Where the buffer holds whole huge pages, its
    // memory is vkiso's own, imported: one fault per 2 MiB. Its tail past
    // the last whole huge page stays in 4 KiB pages, so that a huge page
    // the buffer only begins to use costs no more memory than that.
    const VkDeviceSize huge = size_ / kHugePage * kHugePage;
    if (context.info().type == gpu::DeviceType::cpu && use == gpu::MemoryUse::working && touch == FirstTouch::dense && huge > 0 &&
        context.host_import_alignment() &&
        kHugePage % context.host_import_alignment() == 0) {
        const VkDeviceSize pages = (size_ + kHugePage - 1) / kHugePage * kHugePage;
        if (void* host = map_huge_pages(pages, huge)) {
            Buffer own;
            try {
                own = import_pages(context, host, pages, size_, usage, use);
            } catch (...) {
                unmap_huge_pages(host, pages);
                throw;
            }
            if (own.handle()) {
                own.own_pages_ = host;
                own.own_bytes_ = pages;
                *this = std::move(own);
                return;
            }
            unmap_huge_pages(host, pages);
        }
    }
    try {
        auto ci = vk_struct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
        ci.size = size_;
        ci.usage = usage;
        ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
        VKISO_VK_CHECK(vkCreateBuffer(device, &ci, nullptr, &buffer_));
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(device, buffer_, &req);
        const gpu::MemoryChoice memory = context.memory_type(req.memoryTypeBits, use);
        context.reserve_memory(req.size);
        reserved_ = req.size;
        auto ai = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
        ai.allocationSize = req.size;
        ai.memoryTypeIndex = memory.type;
        const VkResult r = vkAllocateMemory(device, &ai, nullptr, &memory_);
        if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
            throw gpu::OutOfDeviceMemory("device '" + context.info().name + "' could not allocate " +
                                    std::to_string(req.size) + " bytes (" + result_name(r) + ")");
        VKISO_VK_CHECK(r);
        VKISO_VK_CHECK(vkBindBufferMemory(device, buffer_, memory_, 0));
        coherent_ = memory.coherent;
        if (memory.mappable) VKISO_VK_CHECK(vkMapMemory(device, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
        // The driver's own memory of a CPU device where vkiso's pages were
        // not taken (staging, or the driver refused them): its whole huge
        // pages where it is written in full, else 4 KiB pages (the host's
        // heap may be on huge pages, and the driver's memory with it).
        if (mapped_ && context.info().type == gpu::DeviceType::cpu) advise_huge_pages(mapped_, req.size, touch == FirstTouch::dense);
    } catch (...) {
        release();
        throw;
    }
}

Buffer Buffer::import_host(gpu::Context& context, const void* data, VkDeviceSize bytes, VkBufferUsageFlags usage) {
    const std::uint64_t align = context.host_import_alignment();
    if (!align || !bytes) return {};
    const auto address = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t begin = address / align * align;
    const VkDeviceSize pages = (address + bytes - begin + align - 1) / align * align;
    Buffer b = import_pages(context, reinterpret_cast<void*>(begin), pages, pages, usage, std::nullopt);
    b.offset_ = address - begin;
    return b;
}

Buffer Buffer::import_pages(gpu::Context& context, void* pages, VkDeviceSize bytes, VkDeviceSize buffer_bytes,
                            VkBufferUsageFlags usage, std::optional<gpu::MemoryUse> use) {
    const VkDevice device = context.device();
    const VkExternalMemoryHandleTypeFlagBits kind = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
    auto host = vk_struct<VkMemoryHostPointerPropertiesEXT>(VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT);
    if (context.host_pointer_properties()(device, kind, pages, &host) != VK_SUCCESS) return {};

    Buffer b;
    b.context_ = &context;
    b.size_ = buffer_bytes;
    auto external = vk_struct<VkExternalMemoryBufferCreateInfo>(VK_STRUCTURE_TYPE_EXTERNAL_MEMORY_BUFFER_CREATE_INFO);
    external.handleTypes = kind;
    auto ci = vk_struct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
    ci.pNext = &external;
    ci.size = b.size_;
    ci.usage = usage;
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VKISO_VK_CHECK(vkCreateBuffer(device, &ci, nullptr, &b.buffer_));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, b.buffer_, &req);
    const std::uint32_t types = req.memoryTypeBits & host.memoryTypeBits;
    if (!types || req.size > bytes) return {};
    // A buffer for a use takes the type that use prefers, of those the
    // host's pages can be; the caller's data in place takes any.
    gpu::MemoryChoice memory{std::uint32_t(std::countr_zero(types)), true, true};
    if (use) {
        try {
            memory = context.memory_type(types, *use);
        } catch (const Error&) {
            return {};
        }
        if (!memory.mappable || !memory.coherent) return {};  // (invalidate() would need a Vulkan mapping)
        // Counted as the device's own memory for the buffer would be, against
        // the budget (gpu::OutOfDeviceMemory past it).
        context.reserve_memory(req.size);
        b.reserved_ = req.size;
    }
    auto import = vk_struct<VkImportMemoryHostPointerInfoEXT>(VK_STRUCTURE_TYPE_IMPORT_MEMORY_HOST_POINTER_INFO_EXT);
    import.handleType = kind;
    import.pHostPointer = pages;
    auto ai = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    ai.pNext = &import;
    ai.allocationSize = bytes;
    ai.memoryTypeIndex = memory.type;
    if (vkAllocateMemory(device, &ai, nullptr, &b.memory_) != VK_SUCCESS) return {};
    VKISO_VK_CHECK(vkBindBufferMemory(device, b.buffer_, b.memory_, 0));
    if (use) b.mapped_ = pages;  // the host's own pages, coherent: no mapping to make
    return b;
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
    if (mapped_ && !own_pages_) vkUnmapMemory(device, memory_);  // (vkiso's own pages were never mapped by Vulkan)
    if (buffer_) vkDestroyBuffer(device, buffer_, nullptr);
    if (memory_) vkFreeMemory(device, memory_, nullptr);
    unmap_huge_pages(own_pages_, own_bytes_);  // after the memory imported from them is freed
    context_->release_memory(reserved_);
    context_ = nullptr;
    mapped_ = nullptr;
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    own_pages_ = nullptr;
    size_ = reserved_ = own_bytes_ = 0;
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
        offset_ = std::exchange(o.offset_, 0);
        mapped_ = std::exchange(o.mapped_, nullptr);
        own_pages_ = std::exchange(o.own_pages_, nullptr);
        own_bytes_ = std::exchange(o.own_bytes_, 0);
        coherent_ = std::exchange(o.coherent_, true);
    }
    return *this;
}

BufferView make_view(VkDevice device, VkBuffer buffer, VkFormat format, VkDeviceSize bytes) {
    auto ci = vk_struct<VkBufferViewCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO);
    ci.buffer = buffer;
    ci.format = format;
    ci.offset = 0;
    ci.range = bytes;
    VkBufferView view = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateBufferView(device, &ci, nullptr, &view));
    return {device, view};
}

std::uint64_t texel_elements(const gpu::Context& context) {
    return std::min<std::uint64_t>(context.limits().maxTexelBufferElements, INT32_MAX);
}

}  // namespace vkiso::vk
