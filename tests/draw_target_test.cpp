// Extraction recorded into the application's command buffer
// (gpu::Extractor::record): on a device the test makes itself, with the
// validation layer and synchronization validation on, the buffers the
// application owns hold the host API's mesh byte for byte, the draw command
// counts it, and a buffer too small is never written past.
#include "gpu_test_env.hpp"

#include <vkiso/gpu.hpp>
#include <vkiso/post.hpp>

#include <gpu/testing.hpp>  // set_binding_limit, as a device of smaller bindings
#include <objects/objects.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace vkiso {
namespace {

// A Vulkan struct zeroed, with its sType.
template <class T>
T vk(VkStructureType type) {
    T v{};
    v.sType = type;
    return v;
}

void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS) throw std::runtime_error(std::string(what) + " failed: " + std::to_string(r));
}

// What an application does before it hands vkiso its device: an instance with
// validation (synchronization included) and its own messenger, lavapipe's
// device with one graphics and compute queue, a command pool.
class CallerDevice : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        auto app = vk<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
        app.apiVersion = VK_API_VERSION_1_2;
        const char* layers[] = {"VK_LAYER_KHRONOS_validation"};
        const char* extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME};
        const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
        auto features = vk<VkValidationFeaturesEXT>(VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT);
        features.enabledValidationFeatureCount = 1;
        features.pEnabledValidationFeatures = enables;
        auto ici = vk<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
        ici.pNext = &features;
        ici.pApplicationInfo = &app;
        ici.enabledLayerCount = 1;
        ici.ppEnabledLayerNames = layers;
        ici.enabledExtensionCount = 2;
        ici.ppEnabledExtensionNames = extensions;
        check(vkCreateInstance(&ici, nullptr, &instance_), "vkCreateInstance with validation");

        auto mci = vk<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
        mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
        mci.pfnUserCallback = [](VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                 const VkDebugUtilsMessengerCallbackDataEXT* data, void*) -> VkBool32 {
            messages_.push_back(data->pMessage);
            return VK_FALSE;
        };
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        check(create(instance_, &mci, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");

        for (const gpu::DeviceInfo& d : gpu::list_devices())
            if (d.lavapipe) {
                std::uint32_t n = 0;
                vkEnumeratePhysicalDevices(instance_, &n, nullptr);
                std::vector<VkPhysicalDevice> pds(n);
                vkEnumeratePhysicalDevices(instance_, &n, pds.data());
                physical_ = pds.at(d.index);
            }
        ASSERT_NE(physical_, VK_NULL_HANDLE) << "no lavapipe device";
        const float priority = 1.0f;
        auto qci = vk<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
        qci.queueFamilyIndex = 0;  // lavapipe's one family: graphics, compute, transfer
        qci.queueCount = 1;
        qci.pQueuePriorities = &priority;
        auto dci = vk<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
        dci.queueCreateInfoCount = 1;
        dci.pQueueCreateInfos = &qci;
        check(vkCreateDevice(physical_, &dci, nullptr, &device_), "vkCreateDevice");
        vkGetDeviceQueue(device_, 0, 0, &queue_);
        auto pci = vk<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
        pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        check(vkCreateCommandPool(device_, &pci, nullptr, &pool_), "vkCreateCommandPool");

        context_ = new gpu::Context(gpu::AdoptedDevice{instance_, physical_, device_, 0, queue_});
        extractor_ = new gpu::Extractor(*context_);
    }
    static void TearDownTestSuite() {
        delete extractor_;
        delete context_;
        vkDestroyCommandPool(device_, pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        destroy(instance_, messenger_, nullptr);
        vkDestroyInstance(instance_, nullptr);
    }
    void TearDown() override {
        for (const auto& m : messages_) ADD_FAILURE() << "validation: " << m;
        messages_.clear();
    }

    // A buffer of the application's own, in host-visible memory so the test
    // reads it back by mapping; filled with `fill` bytes.
    struct HostBuffer {
        VkBuffer buffer = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        unsigned char* data = nullptr;
        VkDeviceSize size = 0;
        HostBuffer(VkDeviceSize bytes, unsigned char fill) : size(bytes) {
            auto bci = vk<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
            bci.size = bytes;
            bci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                        VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
            check(vkCreateBuffer(device_, &bci, nullptr, &buffer), "vkCreateBuffer");
            VkMemoryRequirements req;
            vkGetBufferMemoryRequirements(device_, buffer, &req);
            VkPhysicalDeviceMemoryProperties props;
            vkGetPhysicalDeviceMemoryProperties(physical_, &props);
            const VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
            auto mai = vk<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
            mai.allocationSize = req.size;
            for (std::uint32_t t = 0; t < props.memoryTypeCount; ++t)
                if ((req.memoryTypeBits & (1u << t)) && (props.memoryTypes[t].propertyFlags & want) == want) {
                    mai.memoryTypeIndex = t;
                    break;
                }
            check(vkAllocateMemory(device_, &mai, nullptr, &memory), "vkAllocateMemory");
            check(vkBindBufferMemory(device_, buffer, memory, 0), "vkBindBufferMemory");
            void* p = nullptr;
            check(vkMapMemory(device_, memory, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory");
            data = static_cast<unsigned char*>(p);
            std::memset(data, fill, bytes);
        }
        ~HostBuffer() {
            vkDestroyBuffer(device_, buffer, nullptr);
            vkFreeMemory(device_, memory, nullptr);
        }
        gpu::BufferRange range(VkDeviceSize bytes) const { return {buffer, 0, bytes}; }
    };

    // The application's frame: begin, let vkiso record, submit, wait.
    static void record_and_run(const gpu::ResidentVolume& volume, float iso, Method method, const gpu::DrawTarget& target) {
        auto ai = vk<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
        ai.commandPool = pool_;
        ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        ai.commandBufferCount = 1;
        VkCommandBuffer cmd = VK_NULL_HANDLE;
        check(vkAllocateCommandBuffers(device_, &ai, &cmd), "vkAllocateCommandBuffers");
        auto bi = vk<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
        bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
        extractor_->record(cmd, volume, iso, method, target);
        // What the header asks of the application before the host reads.
        auto mb = vk<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
        mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr,
                             0, nullptr);
        check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
        auto si = vk<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
        si.commandBufferCount = 1;
        si.pCommandBuffers = &cmd;
        check(vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE), "vkQueueSubmit");
        check(vkQueueWaitIdle(queue_), "vkQueueWaitIdle");
        vkFreeCommandBuffers(device_, pool_, 1, &cmd);
    }

    static inline VkInstance instance_ = VK_NULL_HANDLE;
    static inline VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    static inline VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    static inline VkDevice device_ = VK_NULL_HANDLE;
    static inline VkQueue queue_ = VK_NULL_HANDLE;
    static inline VkCommandPool pool_ = VK_NULL_HANDLE;
    static inline gpu::Context* context_ = nullptr;
    static inline gpu::Extractor* extractor_ = nullptr;
    static inline std::vector<std::string> messages_;
};

constexpr VkDeviceSize kVertexBytes = 24, kTriangleBytes = 12;

// The application's buffers, read back: the host API's bytes, the draw
// command of every index, the status of a mesh that fitted.
TEST_F(CallerDevice, RecordedExtractionGivesTheHostApisBytesForEveryMethod) {
    struct Case {
        const char* object;
        std::size_t n;
        SampleType type;
        float iso;
    };
    for (const Case c : {Case{"torus", 37, SampleType::f32, 0.0f}, Case{"sphere:r=9", 29, SampleType::f32, 0.0f}}) {
        const Volume v = objects::sample_object(objects::parse_object(c.object), {c.n, c.n + 3, c.n - 2});
        const gpu::ResidentVolume resident = extractor_->upload(v);
        for (const Method m : kAllMethods) {
            SCOPED_TRACE(std::string(c.object) + " " + std::string(method_name(m)));
            const Mesh expected = extractor_->extract(v, c.iso, m);
            ASSERT_GT(expected.triangle_count(), 0u);
            // Room for more than the mesh: the unused tail stays as it was.
            const VkDeviceSize vertices = expected.vertex_count() + 17, triangles = expected.triangle_count() + 5;
            HostBuffer vb(vertices * kVertexBytes, 0xA5), ib(triangles * kTriangleBytes, 0xA5), draw(256, 0xA5), status(256, 0xA5);
            const gpu::DrawTarget target{vb.range(vb.size), ib.range(ib.size), draw.range(20), status.range(16)};
            record_and_run(resident, c.iso, m, target);

            Mesh got;
            got.positions.resize(expected.vertex_count());
            got.normals.resize(expected.vertex_count());
            for (std::size_t i = 0; i < got.positions.size(); ++i) {
                std::memcpy(&got.positions[i], vb.data + kVertexBytes * i, 12);
                std::memcpy(&got.normals[i], vb.data + kVertexBytes * i + 12, 12);
            }
            got.indices.resize(expected.indices.size());
            std::memcpy(got.indices.data(), ib.data, got.indices.size() * 4);
            EXPECT_TRUE(got == expected);
            EXPECT_EQ(vb.data[expected.vertex_count() * kVertexBytes], 0xA5);
            EXPECT_EQ(ib.data[expected.triangle_count() * kTriangleBytes], 0xA5);

            VkDrawIndexedIndirectCommand dc;
            std::memcpy(&dc, draw.data, sizeof dc);
            EXPECT_EQ(dc.indexCount, expected.indices.size());
            EXPECT_EQ(dc.instanceCount, 1u);
            EXPECT_EQ(dc.firstIndex, 0u);
            EXPECT_EQ(dc.vertexOffset, 0);
            EXPECT_EQ(dc.firstInstance, 0u);
            const gpu::DrawStatus s = extractor_->read_status(target);
            EXPECT_EQ(s.overflow, 0u);
            EXPECT_EQ(s.vertices, expected.vertex_count());
            EXPECT_EQ(s.triangles, expected.triangle_count());
        }
    }
}

// Typed samples stay typed on the device and give the host API's mesh too.
TEST_F(CallerDevice, RecordedExtractionOfTypedSamplesMatchesTheHostApi) {
    Volume v = Volume::of_type(SampleType::u8, 33, 30, 27);
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) {
                const double r = std::hypot(double(i) - 16, double(j) - 14.5, double(k) - 13);
                v.typed[v.index(i, j, k)] = std::byte(std::uint8_t(std::max(0.0, 255 - 20 * r)));
            }
    const gpu::ResidentVolume resident = extractor_->upload(v);
    for (const Method m : kAllMethods) {
        const Mesh expected = extractor_->extract(v, 99.5f, m);
        gpu::DrawBuffers out = extractor_->allocate(expected.vertex_count(), expected.triangle_count(),
                                                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
        record_and_run(resident, 99.5f, m, out.target());
        const gpu::DrawStatus s = extractor_->read_status(out.target());
        EXPECT_EQ(s.overflow, 0u) << method_name(m);
        EXPECT_EQ(s.vertices, expected.vertex_count()) << method_name(m);
        EXPECT_EQ(s.triangles, expected.triangle_count()) << method_name(m);
    }
}

// Too small a buffer: the status says so with the counts the mesh needs,
// the draw command draws nothing, and the guard bytes past each range the
// application gave stay untouched.
TEST_F(CallerDevice, TooSmallBuffersReportOverflowAndAreNotWrittenPast) {
    const Volume v = objects::sample_object(objects::parse_object("torus"), {40, 36, 32});
    const gpu::ResidentVolume resident = extractor_->upload(v);
    const Mesh expected = extractor_->extract(v, 0.0f, Method::mc);
    struct Room {
        VkDeviceSize vertices, triangles;
    };
    for (const Room room : {Room{expected.vertex_count() / 2, expected.triangle_count() + 1},
                            Room{expected.vertex_count(), expected.triangle_count() - 1}, Room{1, 1}}) {
        const VkDeviceSize guard = 4096;
        HostBuffer vb(room.vertices * kVertexBytes + guard, 0x5A), ib(room.triangles * kTriangleBytes + guard, 0x5A);
        HostBuffer draw(256, 0x5A), status(256, 0x5A);
        const gpu::DrawTarget target{vb.range(room.vertices * kVertexBytes), ib.range(room.triangles * kTriangleBytes),
                                     draw.range(20), status.range(16)};
        record_and_run(resident, 0.0f, Method::mc, target);
        const gpu::DrawStatus s = extractor_->read_status(target);
        EXPECT_EQ(s.overflow, 1u);
        EXPECT_EQ(s.vertices, expected.vertex_count());
        EXPECT_EQ(s.triangles, expected.triangle_count());
        VkDrawIndexedIndirectCommand dc;
        std::memcpy(&dc, draw.data, sizeof dc);
        EXPECT_EQ(dc.indexCount, 0u);
        for (VkDeviceSize b = room.vertices * kVertexBytes; b < vb.size; ++b) ASSERT_EQ(vb.data[b], 0x5A) << "vertex byte " << b;
        for (VkDeviceSize b = room.triangles * kTriangleBytes; b < ib.size; ++b) ASSERT_EQ(ib.data[b], 0x5A) << "index byte " << b;
        for (VkDeviceSize b = 20; b < draw.size; ++b) ASSERT_EQ(draw.data[b], 0x5A);
        for (VkDeviceSize b = 16; b < status.size; ++b) ASSERT_EQ(status.data[b], 0x5A);
    }
}

// A target the device cannot bind, and a volume of more than one slab, are
// refused at record time with what is wrong.
TEST_F(CallerDevice, RecordRefusesWhatItCannotDoWithAClearError) {
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=5"), {16, 16, 16});
    gpu::ResidentVolume resident = extractor_->upload(v);
    HostBuffer vb(1 << 16, 0), ib(1 << 16, 0), draw(256, 0), status(256, 0);
    const gpu::DrawTarget good{vb.range(1 << 16), ib.range(1 << 16), draw.range(20), status.range(16)};
    auto message = [&](const gpu::DrawTarget& t, const gpu::ResidentVolume& r) -> std::string {
        try {
            record_and_run(r, 0.0f, Method::mc, t);
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    };
    gpu::DrawTarget misaligned = good;
    misaligned.vertices.offset = 4;
    misaligned.vertices.size -= 4;
    const VkDeviceSize alignment = context_->limits().minStorageBufferOffsetAlignment;
    if (alignment > 4) {
        EXPECT_NE(message(misaligned, resident).find("minStorageBufferOffsetAlignment"), std::string::npos);
    }
    gpu::DrawTarget no_status = good;
    no_status.status.buffer = VK_NULL_HANDLE;
    EXPECT_NE(message(no_status, resident).find("status has no buffer"), std::string::npos);
    gpu::DrawTarget short_draw = good;
    short_draw.draw.size = 16;
    EXPECT_NE(message(short_draw, resident).find("draw holds 16 bytes"), std::string::npos);

    // A binding of 16 KiB: 16 planes of 16x16 floats, so a 40-plane volume
    // takes several chunks.
    gpu::testing::set_binding_limit(*extractor_, 16384);
    const gpu::ResidentVolume chunked =
        extractor_->upload(objects::sample_object(objects::parse_object("sphere:r=5"), {16, 16, 40}));
    gpu::testing::set_binding_limit(*extractor_, 0);
    ASSERT_GT(chunked.chunk_count(), 1u);
    EXPECT_NE(message(good, chunked).find("record() extracts volumes of one slab"), std::string::npos);
    gpu::ResidentVolume moved = std::move(resident);
    EXPECT_NE(message(good, resident).find("resident volume: empty"), std::string::npos);
    EXPECT_EQ(message(good, moved), "");
}

// The application created its device without shaderFloat64 (and said so,
// by AdoptedDevice's default): smoothing on it is refused, naming the
// feature, before anything is recorded.
TEST_F(CallerDevice, SmoothingOnADeviceWithoutShaderFloat64IsRefusedNamingIt) {
    EXPECT_FALSE(context_->info().float64);
    gpu::DrawBuffers out = extractor_->allocate(100, 100, 0);
    std::string message;
    try {
        context_->submit_and_wait([&](VkCommandBuffer cmd) { extractor_->smooth(cmd, out.target(), TaubinOptions{3}); });
    } catch (const Error& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("shaderFloat64"), std::string::npos) << message;
}

}  // namespace
}  // namespace vkiso
