#include "context.hpp"

#include "vulkan.hpp"

#include <core/device.hpp>

#include <config.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <utility>

namespace vkiso::gpu {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string version_text(std::uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
           std::to_string(VK_API_VERSION_PATCH(v));
}

DeviceType device_type(VkPhysicalDeviceType t) {
    switch (t) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return DeviceType::discrete;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return DeviceType::integrated;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return DeviceType::virtual_gpu;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return DeviceType::cpu;
        default: return DeviceType::other;
    }
}

bool env_flag(const char* name) {
    const char* v = std::getenv(name);
    return v && *v && std::string_view(v) != "0";
}

VkInstance create_instance(bool validation, bool& messenger_available) {
    std::uint32_t version = 0;
    if (vkEnumerateInstanceVersion(&version) != VK_SUCCESS || version < VK_API_VERSION_1_2)
        throw Error("no Vulkan 1.2 loader found (install libvulkan1 and a driver, e.g. mesa-vulkan-drivers)");
    auto app = vk_struct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
    app.pApplicationName = "vkiso";
    app.pEngineName = "vkiso";
    app.apiVersion = VK_API_VERSION_1_2;
    std::vector<const char*> layers, extensions;
    messenger_available = false;
    if (validation) {
        std::uint32_t n = 0;
        VKISO_VK_CHECK(vkEnumerateInstanceLayerProperties(&n, nullptr));
        std::vector<VkLayerProperties> props(n);
        VKISO_VK_CHECK(vkEnumerateInstanceLayerProperties(&n, props.data()));
        const bool found = std::any_of(props.begin(), props.end(),
                                       [](const VkLayerProperties& p) { return std::strcmp(p.layerName, kValidationLayer) == 0; });
        if (!found)
            throw Error("validation was asked for but VK_LAYER_KHRONOS_validation is not installed "
                        "(Debian package vulkan-validationlayers)");
        layers.push_back(kValidationLayer);
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
        extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
        messenger_available = true;
    }
    // Synchronization validation too: lavapipe runs commands in order and
    // hides a missing barrier that a real GPU would not forgive.
    const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    auto features = vk_struct<VkValidationFeaturesEXT>(VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT);
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;
    auto ci = vk_struct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
    if (validation) ci.pNext = &features;
    ci.pApplicationInfo = &app;
    ci.enabledLayerCount = std::uint32_t(layers.size());
    ci.ppEnabledLayerNames = layers.data();
    ci.enabledExtensionCount = std::uint32_t(extensions.size());
    ci.ppEnabledExtensionNames = extensions.data();
    VkInstance instance = VK_NULL_HANDLE;
    const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw Error("no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)");
    VKISO_VK_CHECK(r);
    return instance;
}

std::vector<VkQueueFamilyProperties> queue_families(VkPhysicalDevice pd) {
    std::uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
    families.resize(n);
    return families;
}

}  // namespace

std::string missing_limit(const VkPhysicalDeviceLimits& l) {
    constexpr std::uint64_t group = std::max(VKISO_POINT_GROUP, VKISO_SCAN_GROUP);
    const struct {
        const char* name;
        std::uint64_t have, need;
    } needs[] = {
        {"maxComputeWorkGroupInvocations", l.maxComputeWorkGroupInvocations, group},
        {"maxComputeWorkGroupSize[0]", l.maxComputeWorkGroupSize[0], group},
        {"maxComputeWorkGroupCount[0]", l.maxComputeWorkGroupCount[0], VKISO_MAX_GROUPS_X},
        {"maxComputeWorkGroupCount[1]", l.maxComputeWorkGroupCount[1], 1},
        {"maxComputeWorkGroupCount[2]", l.maxComputeWorkGroupCount[2], 3},  // a one-plane slab's extended planes
        {"maxPushConstantsSize", l.maxPushConstantsSize, sizeof(PointPass)},
        {"maxComputeSharedMemorySize", l.maxComputeSharedMemorySize, VKISO_SCAN_SHARED_BYTES},
        {"maxBoundDescriptorSets", l.maxBoundDescriptorSets, 1},
        {"maxPerStageDescriptorStorageBuffers", l.maxPerStageDescriptorStorageBuffers, VKISO_POINT_BINDINGS - VKISO_POINT_TEXEL_BINDINGS},
        {"maxDescriptorSetStorageBuffers", l.maxDescriptorSetStorageBuffers, VKISO_POINT_BINDINGS - VKISO_POINT_TEXEL_BINDINGS},
        // (Uniform texel buffers count as sampled images.)
        {"maxPerStageDescriptorSampledImages", l.maxPerStageDescriptorSampledImages, VKISO_POINT_TEXEL_BINDINGS},
        {"maxDescriptorSetSampledImages", l.maxDescriptorSetSampledImages, VKISO_POINT_TEXEL_BINDINGS},
    };
    for (const auto& n : needs)
        if (n.have < n.need)
            return std::string("limit ") + n.name + " is " + std::to_string(n.have) + "; vkiso needs at least " +
                   std::to_string(n.need);
    return "";
}

namespace {

DeviceInfo describe(VkPhysicalDevice pd, std::uint32_t index) {
    auto driver = vk_struct<VkPhysicalDeviceDriverProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES);
    auto subgroup = vk_struct<VkPhysicalDeviceSubgroupProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES);
    subgroup.pNext = &driver;
    auto props = vk_struct<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
    props.pNext = &subgroup;
    auto m3 = vk_struct<VkPhysicalDeviceMaintenance3Properties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES);
    driver.pNext = &m3;
    auto fc = vk_struct<VkPhysicalDeviceFloatControlsProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FLOAT_CONTROLS_PROPERTIES);
    m3.pNext = &fc;
    vkGetPhysicalDeviceProperties2(pd, &props);
    const VkPhysicalDeviceProperties& p = props.properties;

    DeviceInfo info;
    info.index = index;
    info.name = p.deviceName;
    info.type = device_type(p.deviceType);
    info.driver = driver.driverName;
    info.driver_info = driver.driverInfo;
    info.api_version = version_text(p.apiVersion);
    info.lavapipe = driver.driverID == VK_DRIVER_ID_MESA_LLVMPIPE;
    info.subgroup_size = subgroup.subgroupSize;
    const VkSubgroupFeatureFlags needed = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
    info.subgroup_arithmetic = (subgroup.supportedOperations & needed) == needed &&
                               (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) != 0;
    info.max_storage_buffer_range = p.limits.maxStorageBufferRange;
    info.max_memory_allocation_size = m3.maxMemoryAllocationSize;
    info.denorm_preserve = fc.shaderDenormPreserveFloat32 == VK_TRUE;
    VkPhysicalDeviceFeatures features{};
    vkGetPhysicalDeviceFeatures(pd, &features);
    info.float64 = features.shaderFloat64 == VK_TRUE;
    VkPhysicalDeviceMemoryProperties mem;
    vkGetPhysicalDeviceMemoryProperties(pd, &mem);
    for (std::uint32_t h = 0; h < mem.memoryHeapCount; ++h)
        if (mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            info.device_local_heap_bytes = std::max<std::uint64_t>(info.device_local_heap_bytes, mem.memoryHeaps[h].size);

    const auto queues = queue_families(pd);
    const bool compute = std::any_of(queues.begin(), queues.end(),
                                     [](const VkQueueFamilyProperties& q) { return (q.queueFlags & VK_QUEUE_COMPUTE_BIT) != 0; });
    if (p.apiVersion < VK_API_VERSION_1_2) info.why_unusable = "Vulkan " + info.api_version + " < 1.2";
    else if (!compute) info.why_unusable = "no compute queue";
    else if (!info.subgroup_arithmetic) info.why_unusable = "no subgroup arithmetic in compute shaders";
    else info.why_unusable = missing_limit(p.limits);
    info.usable = info.why_unusable.empty();
    return info;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
    std::uint32_t n = 0;
    VKISO_VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
    std::vector<VkPhysicalDevice> pds(n);
    VKISO_VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, pds.data()));
    pds.resize(n);
    return pds;
}

std::vector<DeviceInfo> describe_all(const std::vector<VkPhysicalDevice>& pds) {
    std::vector<DeviceInfo> infos;
    std::uint32_t gpus = 0;
    for (std::uint32_t i = 0; i < pds.size(); ++i) {
        infos.push_back(describe(pds[i], i));
        if (infos.back().type != DeviceType::cpu) infos.back().gpu_ordinal = gpus++;
    }
    return infos;
}

// Picks the device `want` names among `infos`; -1 when none.
int choose(const std::vector<DeviceInfo>& infos, const DeviceSpec& want) {
    auto first = [&](auto pred) {
        for (std::size_t i = 0; i < infos.size(); ++i)
            if (infos[i].usable && pred(infos[i])) return int(i);
        return -1;
    };
    auto is_gpu = [](const DeviceInfo& d) { return d.type != DeviceType::cpu; };
    switch (want.kind) {
        case DeviceSpec::Kind::lavapipe: return first([](const DeviceInfo& d) { return d.lavapipe; });
        case DeviceSpec::Kind::gpu:
            if (!want.has_ordinal) return first(is_gpu);
            return first([&](const DeviceInfo& d) { return is_gpu(d) && d.gpu_ordinal == want.ordinal; });
        case DeviceSpec::Kind::automatic: {
            const int gpu = first(is_gpu);
            return gpu >= 0 ? gpu : first([](const DeviceInfo& d) { return d.lavapipe; });
        }
        case DeviceSpec::Kind::reference:
        case DeviceSpec::Kind::cpu: break;
    }
    return -1;  // not reached: the constructor refuses the CPU devices
}

}  // namespace

VKAPI_ATTR VkBool32 VKAPI_CALL Context::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<Context*>(user);
    if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        std::lock_guard lock(self->messages_mutex_);
        self->messages_.push_back(data && data->pMessage ? data->pMessage : "(no message)");
    }
    return VK_FALSE;
}

Context::Context(const ContextOptions& options)
    : force_staging_(options.force_staging || env_flag("VKISO_FORCE_STAGING")), budget_(options.memory_budget) {
    // The device string first, so a bad one is refused before any Vulkan work.
    const DeviceSpec want = parse_device(options.device);
    if (!want.vulkan())
        throw Error("device '" + want.text + "' is not a Vulkan device; expected auto, lavapipe, gpu or gpu:K");
    const bool validation = options.validation || env_flag("VKISO_VALIDATION");
    bool messenger = false;
    instance_ = create_instance(validation, messenger);
    try {
        if (messenger) {
            auto ci = vk_struct<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
            ci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
            ci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                             VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
            ci.pfnUserCallback = &Context::on_message;
            ci.pUserData = this;
            auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
                vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
            if (!create) throw Error("the validation layer offers no debug messenger");
            VKISO_VK_CHECK(create(instance_, &ci, nullptr, &messenger_));
        }
        const auto pds = physical_devices(instance_);
        const auto infos = describe_all(pds);
        const int chosen = choose(infos, want);
        if (chosen < 0) {
            std::string found;
            for (const auto& d : infos)
                found += (found.empty() ? "" : "; ") + d.name + " (" + std::string(device_type_name(d.type)) +
                         (d.usable ? "" : ", " + d.why_unusable) + ")";
            throw Error("no usable Vulkan device matches '" + options.device + "' (found: " +
                        (found.empty() ? "none" : found) + ")");
        }
        physical_ = pds[std::size_t(chosen)];
        info_ = infos[std::size_t(chosen)];
        create_device(options.graphics);
        create_command_pool();
    } catch (...) {
        release();
        throw;
    }
}

Context::Context(const AdoptedDevice& adopted) : owns_(false) {
    if (!adopted.instance || !adopted.physical_device || !adopted.device || !adopted.queue)
        throw Error("adopted device: instance, physical device, device and queue must all be given");
    instance_ = adopted.instance;
    physical_ = adopted.physical_device;
    device_ = adopted.device;
    queue_ = adopted.queue;
    queue_family_ = adopted.queue_family;
    const auto families = queue_families(physical_);
    if (queue_family_ >= families.size() || !(families[queue_family_].queueFlags & VK_QUEUE_COMPUTE_BIT))
        throw Error("adopted device: queue family " + std::to_string(queue_family_) + " has no VK_QUEUE_COMPUTE_BIT");
    info_ = describe(physical_, 0);
    if (!info_.usable) throw Error("adopted device '" + info_.name + "' is not usable: " + info_.why_unusable);
    info_.float64 = info_.float64 && adopted.shader_float64;  // offered, and enabled by the application
    read_device_properties();
    try {
        create_command_pool();
    } catch (...) {
        release();
        throw;
    }
}

void Context::create_device(bool graphics) {
    const auto queues = queue_families(physical_);
    const std::uint32_t nq = std::uint32_t(queues.size());
    const VkQueueFlags need = graphics ? VkQueueFlags(VK_QUEUE_COMPUTE_BIT | VK_QUEUE_GRAPHICS_BIT) : VkQueueFlags(VK_QUEUE_COMPUTE_BIT);
    // Prefer a compute-only family (an async compute queue), else any with
    // compute; a caller that draws on the same queue needs graphics too.
    int family = -1;
    for (std::uint32_t q = 0; q < nq && !graphics; ++q)
        if ((queues[q].queueFlags & VK_QUEUE_COMPUTE_BIT) && !(queues[q].queueFlags & VK_QUEUE_GRAPHICS_BIT)) family = int(q);
    for (std::uint32_t q = 0; q < nq && family < 0; ++q)
        if ((queues[q].queueFlags & need) == need) family = int(q);
    if (family < 0) throw Error("device '" + info_.name + "' has no queue family with both graphics and compute");
    queue_family_ = std::uint32_t(family);
    const float priority = 1.0f;
    auto qci = vk_struct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
    qci.queueFamilyIndex = queue_family_;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    // Where the device can read host memory in place (VK_EXT_external_memory_host),
    // the extractor uses the caller's samples without copying them.
    std::vector<const char*> extensions;
    std::uint32_t n = 0;
    VKISO_VK_CHECK(vkEnumerateDeviceExtensionProperties(physical_, nullptr, &n, nullptr));
    std::vector<VkExtensionProperties> available(n);
    VKISO_VK_CHECK(vkEnumerateDeviceExtensionProperties(physical_, nullptr, &n, available.data()));
    for (const auto& e : available)
        if (std::string_view(e.extensionName) == VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME)
            extensions.push_back(VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
    auto dci = vk_struct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.enabledExtensionCount = std::uint32_t(extensions.size());
    dci.ppEnabledExtensionNames = extensions.data();
    // shaderFloat64 where offered: the GPU's smoothing computes in double,
    // as the CPU's does (src/gpu/smooth.cpp).
    VkPhysicalDeviceFeatures offered{}, enabled{};
    vkGetPhysicalDeviceFeatures(physical_, &offered);
    enabled.shaderFloat64 = offered.shaderFloat64;
    dci.pEnabledFeatures = &enabled;
    VKISO_VK_CHECK(vkCreateDevice(physical_, &dci, nullptr, &device_));
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
    read_device_properties();
    if (!extensions.empty() && maps_working_) {
        auto host = vk_struct<VkPhysicalDeviceExternalMemoryHostPropertiesEXT>(
            VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_MEMORY_HOST_PROPERTIES_EXT);
        auto props = vk_struct<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
        props.pNext = &host;
        vkGetPhysicalDeviceProperties2(physical_, &props);
        host_pointer_properties_ = reinterpret_cast<PFN_vkGetMemoryHostPointerPropertiesEXT>(
            vkGetDeviceProcAddr(device_, "vkGetMemoryHostPointerPropertiesEXT"));
        if (host_pointer_properties_) host_import_alignment_ = host.minImportedHostPointerAlignment;
    }
}

void Context::read_device_properties() {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(physical_, &p);
    limits_ = p.limits;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
    const auto families = queue_families(physical_);
    if (queue_family_ >= families.size())
        throw Error("queue family " + std::to_string(queue_family_) + " does not exist on '" + info_.name + "'");
    timestamps_ = families[queue_family_].timestampValidBits > 0;
    const VkMemoryPropertyFlags unified = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                          VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
    maps_working_ = false;
    for (std::uint32_t t = 0; t < memory_.memoryTypeCount && !force_staging_; ++t)
        if ((memory_.memoryTypes[t].propertyFlags & unified) == unified) maps_working_ = true;
}

void Context::create_command_pool() {
    auto ci = vk_struct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
    // No reset flag: every command buffer is freed after its one submission.
    ci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    ci.queueFamilyIndex = queue_family_;
    VKISO_VK_CHECK(vkCreateCommandPool(device_, &ci, nullptr, &pool_));
    auto fci = vk_struct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
    VKISO_VK_CHECK(vkCreateFence(device_, &fci, nullptr, &fence_));
}

Context::~Context() { release(); }

void Context::release() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        if (fence_) vkDestroyFence(device_, fence_, nullptr);
        if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
        fence_ = VK_NULL_HANDLE;
        pool_ = VK_NULL_HANDLE;
    }
    if (!owns_) return;
    if (device_) vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
        messenger_ = VK_NULL_HANDLE;
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
}

MemoryChoice Context::memory_type(std::uint32_t allowed_bits, MemoryUse use) const {
    constexpr VkMemoryPropertyFlags local = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                    visible = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                                    coherent = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                    cached = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
    // Preferences, best first; the first type that has every flag wins.
    std::vector<VkMemoryPropertyFlags> wants;
    switch (use) {
        case MemoryUse::working:
            if (maps_working_) wants = {local | visible | coherent | cached};
            wants.push_back(local);
            wants.push_back(0);  // a device with no device-local type at all
            break;
        case MemoryUse::upload: wants = {visible | coherent}; break;
        case MemoryUse::readback: wants = {visible | coherent | cached, visible | cached, visible | coherent}; break;
    }
    for (VkMemoryPropertyFlags want : wants)
        for (std::uint32_t t = 0; t < memory_.memoryTypeCount; ++t) {
            const VkMemoryPropertyFlags flags = memory_.memoryTypes[t].propertyFlags;
            if (!(allowed_bits >> t & 1) || (flags & want) != want) continue;
            // Working buffers are mapped only in the unified case above.
            const bool map = use != MemoryUse::working || (want & visible);
            return {t, map, (flags & coherent) != 0};
        }
    throw Error("device '" + info_.name + "' has no memory type for vkiso's " +
                (use == MemoryUse::working ? "working" : "staging") + " buffers");
}

void Context::reserve_memory(std::uint64_t bytes) {
    if (budget_ && allocated_ + bytes > budget_)
        throw OutOfDeviceMemory("device '" + info_.name + "': " + std::to_string(bytes) + " more bytes would pass the budget of " +
                                std::to_string(budget_));
    allocated_ += bytes;
}

std::vector<std::string> Context::validation_messages() const {
    std::lock_guard lock(messages_mutex_);
    return messages_;
}

std::vector<std::string> Context::take_validation_messages() {
    std::lock_guard lock(messages_mutex_);
    return std::exchange(messages_, {});
}

VkCommandBuffer Context::begin_commands() {
    auto ai = vk_struct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkAllocateCommandBuffers(device_, &ai, &cmd));
    auto bi = vk_struct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    const VkResult r = vkBeginCommandBuffer(cmd, &bi);
    if (r != VK_SUCCESS) {
        vkFreeCommandBuffers(device_, pool_, 1, &cmd);
        VKISO_VK_CHECK(r);
    }
    return cmd;
}

void Context::end_submit_wait(VkCommandBuffer cmd) {
    struct Free {  // the command buffer goes back to the pool whatever happens
        Context* c;
        VkCommandBuffer b;
        ~Free() { vkFreeCommandBuffers(c->device_, c->pool_, 1, &b); }
    } free_it{this, cmd};
    VKISO_VK_CHECK(vkEndCommandBuffer(cmd));
    auto si = vk_struct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    VKISO_VK_CHECK(vkResetFences(device_, 1, &fence_));
    VKISO_VK_CHECK(vkQueueSubmit(queue_, 1, &si, fence_));
    VKISO_VK_CHECK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
}

std::string_view device_type_name(DeviceType type) {
    switch (type) {
        case DeviceType::discrete: return "discrete";
        case DeviceType::integrated: return "integrated";
        case DeviceType::virtual_gpu: return "virtual";
        case DeviceType::cpu: return "cpu";
        case DeviceType::other: break;
    }
    return "other";
}

std::string select_as(const DeviceInfo& info) {
    if (info.lavapipe) return "lavapipe";
    return info.type == DeviceType::cpu ? "" : "gpu:" + std::to_string(info.gpu_ordinal);
}

std::string device_label(const DeviceInfo& info) {
    const std::string as = select_as(info);
    if (info.lavapipe) return as;
    return as.empty() ? info.name : as + " (" + info.name + ")";
}

std::vector<DeviceInfo> list_devices() {
    bool unused = false;
    VkInstance instance = create_instance(false, unused);
    try {
        auto infos = describe_all(physical_devices(instance));
        vkDestroyInstance(instance, nullptr);
        return infos;
    } catch (...) {
        vkDestroyInstance(instance, nullptr);
        throw;
    }
}

}  // namespace vkiso::gpu
