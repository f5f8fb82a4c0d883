// The Vulkan context: instance, physical device, device and one compute
// queue, owned or adopted from the application. No global state: everything
// vkiso does on a GPU goes through one of these.
#pragma once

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
};

struct ContextOptions {
    // auto (a real GPU, else lavapipe), lavapipe, gpu (the first real GPU) or gpu:K.
    std::string device = "auto";
    // Enable the Khronos validation layer and record every message it sends.
    // Also enabled by the environment variable VKISO_VALIDATION=1.
    bool validation = false;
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

    // Memory type for buffers the host maps: host-visible and coherent,
    // device-local when there is such a type (lavapipe has only that one).
    std::uint32_t memory_type(std::uint32_t allowed_bits) const;

    // Messages the validation layer has sent so far (empty when it is off).
    std::vector<std::string> validation_messages() const;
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

    mutable std::mutex messages_mutex_;
    std::vector<std::string> messages_;
    static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT*, void*);
};

// What to pass to --device to get this device: "lavapipe", "gpu:K", or ""
// for a CPU driver other than lavapipe.
std::string select_as(const DeviceInfo& info);
// How output names the device: select_as, with the device's name for GPUs.
std::string device_label(const DeviceInfo& info);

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
