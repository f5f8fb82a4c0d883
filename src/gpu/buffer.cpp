#include "buffer.hpp"

#include "vk_check.hpp"

#include <bit>
#include <cstdint>
#include <string>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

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
#if defined(MADV_HUGEPAGE)
        // A CPU device's memory is the host's, and its first touch faults in
        // every page: 4 KiB pages make an upload of a large volume cost more
        // in faults (on a VM above all) than the copy itself. Huge pages
        // where the system gives them only on request; a hint, so its
        // result does not matter.
        constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
        if (mapped_ && context.info().type == "cpu" && req.size >= 2 * huge) {
            const auto at = reinterpret_cast<std::uintptr_t>(mapped_);
            const std::uintptr_t begin = (at + huge - 1) / huge * huge, end = (at + req.size) / huge * huge;
            if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
        }
#endif
    } catch (...) {
        release();
        throw;
    }
}

Buffer Buffer::import_host(Context& context, const void* data, VkDeviceSize bytes, VkBufferUsageFlags usage) {
    const std::uint64_t align = context.host_import_alignment();
    if (!align || !bytes) return {};
    const VkDevice device = context.device();
    const auto address = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t begin = address / align * align;
    void* pages = reinterpret_cast<void*>(begin);
    const VkExternalMemoryHandleTypeFlagBits kind = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
    auto host = vk_struct<VkMemoryHostPointerPropertiesEXT>(VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT);
    if (context.host_pointer_properties()(device, kind, pages, &host) != VK_SUCCESS) return {};

    Buffer b;
    b.context_ = &context;
    b.size_ = (address + bytes - begin + align - 1) / align * align;
    b.offset_ = address - begin;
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
    if (!types || req.size > b.size_) return {};
    auto import = vk_struct<VkImportMemoryHostPointerInfoEXT>(VK_STRUCTURE_TYPE_IMPORT_MEMORY_HOST_POINTER_INFO_EXT);
    import.handleType = kind;
    import.pHostPointer = pages;
    auto ai = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    ai.pNext = &import;
    ai.allocationSize = b.size_;
    ai.memoryTypeIndex = std::uint32_t(std::countr_zero(types));
    if (vkAllocateMemory(device, &ai, nullptr, &b.memory_) != VK_SUCCESS) return {};
    VKISO_VK_CHECK(vkBindBufferMemory(device, b.buffer_, b.memory_, 0));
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
        offset_ = std::exchange(o.offset_, 0);
        mapped_ = std::exchange(o.mapped_, nullptr);
        coherent_ = std::exchange(o.coherent_, true);
    }
    return *this;
}

}  // namespace vkiso::gpu
