// The Vulkan context: instance, physical device, device and one compute
// queue, owned or adopted from the application. No global state: everything
// vkiso does on a GPU goes through one of these.
#pragma once

#include <vkiso/vkiso.hpp>

#include <vulkan/vulkan.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace vkiso::gpu {

// What vkiso knows about a Vulkan device (vkiso devices).
struct DeviceInfo {
    std::uint32_t index = 0;     // in vkEnumeratePhysicalDevices order
    std::string name;            // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    std::string type;            // discrete, integrated, virtual, cpu, other
    std::string driver;          // driver name, e.g. "llvmpipe"
    std::string driver_info;     // driver version text
    std::string api_version;     // e.g. "1.3.230"
    bool lavapipe = false;       // Mesa's software rasteriser (VK_DRIVER_ID_MESA_LLVMPIPE)
    bool usable = false;         // Vulkan 1.2, a compute queue, subgroup arithmetic
    std::string why_unusable;
    std::uint32_t subgroup_size = 0;
    bool subgroup_arithmetic = false;
    std::uint64_t max_storage_buffer_range = 0;
    std::uint64_t max_memory_allocation_size = 0;
    std::uint64_t device_local_heap_bytes = 0;
    std::uint32_t gpu_ordinal = 0;  // K in gpu:K, for non-CPU devices
    // The shaders can ask for fp32 denormals to be kept (DenormPreserve); then
    // positions and normals match the reference bit for bit even where an
    // intermediate is denormal. Topology never depends on it (core/denormal.hpp).
    bool denorm_preserve = false;
};

// How a buffer's memory is used, which decides its memory type.
enum class MemoryUse {
    working,   // read and written by shaders: device-local; mapped where that memory is also host-visible and cached
    upload,    // staging the host writes and the device copies from: host-visible, coherent
    readback,  // staging the device copies into and the host reads: host-visible, cached where offered
};

// A memory type picked for a use, and what the host may do with it.
struct MemoryChoice {
    std::uint32_t type = 0;
    bool mappable = false;  // host-visible: vkiso maps it
    bool coherent = false;  // host-coherent: no flush or invalidate needed
};

struct ContextOptions {
    // auto (a real GPU, else lavapipe), lavapipe, gpu (the first real GPU) or gpu:K.
    std::string device = "auto";
    // Enable the Khronos validation layer, with synchronization validation,
    // and record every message it sends. Also enabled by the environment
    // variable VKISO_VALIDATION=1.
    bool validation = false;
    // Move data through staging buffers even where device memory is
    // host-visible (lavapipe, integrated GPUs), as on a discrete GPU; also
    // VKISO_FORCE_STAGING=1. For testing the discrete path.
    bool force_staging = false;
    // Refuse allocations that would take vkiso's device memory past this many
    // bytes, as a full device would (0: no budget but the device's own).
    std::uint64_t memory_budget = 0;
};

// Handles an application hands in (the embedding path). vkiso does not
// destroy them; the queue family must support compute.
struct AdoptedDevice {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    std::uint32_t queue_family = 0;
    VkQueue queue = VK_NULL_HANDLE;
};

class Context {
public:
    // Creates an instance and a device chosen by options.device. Throws
    // vkiso::Error naming the device asked for and the devices found when none
    // matches.
    explicit Context(const ContextOptions& options = {});
    // Uses the application's own handles; destroys nothing of theirs.
    explicit Context(const AdoptedDevice& adopted);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical_device() const { return physical_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    std::uint32_t queue_family() const { return queue_family_; }
    const DeviceInfo& info() const { return info_; }
    const VkPhysicalDeviceLimits& limits() const { return limits_; }
    double timestamp_period_ns() const { return limits_.timestampPeriod; }
    // Whether the compute queue writes timestamps (for per-pass timings).
    bool has_timestamps() const { return timestamps_; }

    // The memory type for `use` among `allowed_bits`. Working memory is
    // mapped only where device-local memory is also host-visible, coherent
    // and cached (lavapipe, integrated GPUs): reading a discrete card's BAR
    // is slow, and without resizable BAR that heap holds only 256 MiB.
    MemoryChoice memory_type(std::uint32_t allowed_bits, MemoryUse use) const;
    // Whether working buffers are mapped, so the host reads and writes them
    // directly instead of through staging buffers.
    bool maps_working_memory() const { return maps_working_; }

    // Whether buffers may alias host memory in place (Buffer::import_host):
    // only on a device whose working memory is the host's (lavapipe,
    // integrated GPUs) and that offers VK_EXT_external_memory_host. The
    // alignment, in bytes, of what may be imported; 0 where nothing may.
    std::uint64_t host_import_alignment() const { return host_import_alignment_; }
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties() const { return host_pointer_properties_; }

    // Device memory vkiso holds, checked against ContextOptions::memory_budget
    // (Buffer calls these).
    void reserve_memory(std::uint64_t bytes);
    void release_memory(std::uint64_t bytes) { allocated_ -= bytes; }

    // Messages the validation layer has sent so far (empty when it is off).
    std::vector<std::string> validation_messages() const;
    // The messages so far, forgetting them (for a test that provokes one).
    std::vector<std::string> take_validation_messages();
    bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }

    // Records commands with `record`, submits them and waits for the queue.
    template <class Record>
    void submit_and_wait(Record record);

    VkCommandBuffer begin_commands();
    void end_submit_wait(VkCommandBuffer cmd);

private:
    void create_device();
    void read_device_properties();  // limits, memory types, timestamp support
    void release();  // destroys what this context owns; safe to call twice
    void create_command_pool();

    bool owns_ = true;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    std::uint32_t queue_family_ = 0;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    DeviceInfo info_;
    VkPhysicalDeviceLimits limits_{};
    VkPhysicalDeviceMemoryProperties memory_{};
    bool timestamps_ = false;
    bool force_staging_ = false;
    bool maps_working_ = false;
    std::uint64_t host_import_alignment_ = 0;
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties_ = nullptr;
    std::uint64_t budget_ = 0, allocated_ = 0;

    mutable std::mutex messages_mutex_;
    std::vector<std::string> messages_;
    static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT*, void*);
};

// The limits vkiso's shaders and dispatches rely on, read from the device
// rather than assumed: the first one below what vkiso needs ("limit NAME is
// X; vkiso needs at least Y"), or "". Each need is at or under Vulkan's
// guaranteed minimum but one: 12 storage buffers a stage, where Vulkan
// promises 4 and desktop drivers (and lavapipe) offer thousands or more. A device that fails is
// listed as unusable, and adopting it is an error with this message.
std::string missing_limit(const VkPhysicalDeviceLimits& limits);

// What to pass to --device to get this device: "lavapipe", "gpu:K", or ""
// for a CPU driver other than lavapipe.
std::string select_as(const DeviceInfo& info);
// How output names the device: select_as, with the device's name for GPUs.
std::string device_label(const DeviceInfo& info);

// Thrown when a device allocation fails (or would pass the budget): the
// extractor answers with thinner slabs before it gives up.
struct OutOfDeviceMemory : Error {
    using Error::Error;
};

// Every Vulkan device vkiso can see, usable or not. Throws vkiso::Error when
// there is no Vulkan loader or driver at all.
std::vector<DeviceInfo> list_devices();

template <class Record>
void Context::submit_and_wait(Record record) {
    VkCommandBuffer cmd = begin_commands();
    record(cmd);
    end_submit_wait(cmd);
}

}  // namespace vkiso::gpu
