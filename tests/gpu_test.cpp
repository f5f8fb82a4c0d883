// The Vulkan path on lavapipe: byte-identical to the reference for every
// method, any volume size, slabbed or not, with the Khronos validation layer
// watching (any message it sends fails the test).
#include "mesh_checks.hpp"

#include <gpu/context.hpp>
#include <gpu/extractor.hpp>
#include <io/volume_readers.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <gtest/gtest.h>

#include <memory>

namespace vkiso {
namespace {

class Lavapipe : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        context_ = std::make_unique<gpu::Context>(gpu::ContextOptions{"lavapipe", true});
        extractor_ = std::make_unique<gpu::Extractor>(*context_);
    }
    static void TearDownTestSuite() {
        extractor_.reset();
        context_.reset();
    }
    void TearDown() override {
        for (const auto& m : context_->validation_messages()) ADD_FAILURE() << "validation: " << m;
    }

    // Extracts on lavapipe and on the CPU and expects the same bytes.
    static void expect_identical(const Volume& v, float iso, Method m, const std::string& what) {
        const Mesh cpu = reference::extract(v, iso, m);
        const Mesh gpu = extractor_->extract(v, iso, m);
        EXPECT_EQ(gpu.vertex_count(), cpu.vertex_count()) << what;
        EXPECT_EQ(gpu.triangle_count(), cpu.triangle_count()) << what;
        EXPECT_TRUE(test::same_bytes(gpu, cpu)) << what << ": first differing vertex " << first_difference(gpu, cpu);
    }
    static std::string first_difference(const Mesh& a, const Mesh& b) {
        for (std::size_t v = 0; v < std::min(a.vertex_count(), b.vertex_count()); ++v)
            if (std::memcmp(&a.positions[v], &b.positions[v], 12) || std::memcmp(&a.normals[v], &b.normals[v], 12))
                return std::to_string(v);
        for (std::size_t i = 0; i < std::min(a.indices.size(), b.indices.size()); ++i)
            if (a.indices[i] != b.indices[i]) return "none; first differing index " + std::to_string(i);
        return "none";
    }

    static std::unique_ptr<gpu::Context> context_;
    static std::unique_ptr<gpu::Extractor> extractor_;
};
std::unique_ptr<gpu::Context> Lavapipe::context_;
std::unique_ptr<gpu::Extractor> Lavapipe::extractor_;

TEST_F(Lavapipe, IsTheDeviceInUse) { EXPECT_TRUE(context_->info().lavapipe) << context_->info().name; }

TEST_F(Lavapipe, PaperObjectsMatchTheReferenceByteForByte) {
    for (const std::string& id : objects::object_ids()) {
        const Volume v = objects::sample_object(objects::parse_object(id), {64, 64, 64});
        for (Method m : kAllMethods) expect_identical(v, 0.0f, m, id + " " + std::string(method_name(m)));
    }
}

TEST_F(Lavapipe, RandomFieldsOfOddSizesMatchTheReference) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        Volume v = test::random_field(37, 53, 29, seed);
        v.spacing = glm::vec3(0.7f, 1.3f, 2.1f);
        v.origin = glm::vec3(-5.0f, 2.5f, 100.0f);
        for (Method m : kAllMethods) expect_identical(v, 0.05f, m, "seed " + std::to_string(seed) + " " + std::string(method_name(m)));
    }
}

TEST_F(Lavapipe, SamplesEqualToTheIsoMatchTheReference) {
    Volume v = test::random_field(23, 19, 21, 11);
    for (float& s : v.samples) s = std::round(s * 2.0f) * 0.5f;  // many samples exactly 0 = iso
    for (Method m : kAllMethods) expect_identical(v, 0.0f, m, std::string(method_name(m)));
}

TEST_F(Lavapipe, AllInsideAndAllOutsideGiveNoTrianglesAndNoError) {
    Volume v;
    v.nx = 9, v.ny = 7, v.nz = 5;
    v.samples.assign(v.size(), 1.0f);
    for (Method m : kAllMethods)
        for (float iso : {0.0f, 2.0f}) {
            const Mesh mesh = extractor_->extract(v, iso, m);
            EXPECT_EQ(mesh.triangle_count(), 0u);
            EXPECT_EQ(mesh.vertex_count(), 0u);
        }
}

TEST_F(Lavapipe, SmallestGridMatchesTheReference) {
    Volume v;
    v.nx = v.ny = v.nz = 2;
    v.samples = {-1, 1, 1, 1, 1, 1, 1, 2};
    for (Method m : kAllMethods) expect_identical(v, 0.0f, m, std::string(method_name(m)));
}

TEST_F(Lavapipe, ThinSlabsGiveTheOneShotResult) {
    Volume v = test::random_field(21, 17, 40, 5);
    for (std::size_t cap : {std::size_t(21 * 17 * 3), std::size_t(21 * 17 * 5), std::size_t(21 * 17 * 11)}) {
        extractor_->set_max_slab_points(cap);
        for (Method m : kAllMethods) expect_identical(v, 0.0f, m, "cap " + std::to_string(cap) + " " + std::string(method_name(m)));
    }
    extractor_->set_max_slab_points(0);
}

// Over lavapipe's 128 MiB storage-buffer range: must be slabbed.
TEST_F(Lavapipe, VolumeOverOneBufferBindingIsSlabbedAndMatches) {
    const std::size_t n[3] = {340, 330, 300};  // 33.7 M samples, 135 MB
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=140"), {n[0], n[1], n[2]});
    ASSERT_GT(v.size() * sizeof(float), context_->info().max_storage_buffer_range);
    gpu::PassTimes times;
    const Mesh cpu = reference::extract(v, 0.0f, Method::mc);
    const Mesh gpu = extractor_->extract(v, 0.0f, Method::mc, &times);
    EXPECT_GT(times.slabs, 1u);
    EXPECT_TRUE(test::same_bytes(gpu, cpu)) << first_difference(gpu, cpu);
}

// A real MRI scan (Debian's mricron-data, installed by scripts/install-deps.sh):
// 181x217x181 u8 with a world frame, the head surface at iso 49.5.
TEST_F(Lavapipe, RealScanMatchesTheReferenceForEveryMethod) {
    const Volume v = io::read_volume("/usr/share/mricron/templates/ch2.nii.gz");
    for (Method m : kAllMethods) expect_identical(v, 49.5f, m, "ch2 " + std::string(method_name(m)));
}

TEST_F(Lavapipe, TwoRunsGiveTheSameBytes) {
    const Volume v = objects::sample_object(objects::parse_object("noisedsph"), {48, 48, 48});
    for (Method m : kAllMethods) EXPECT_TRUE(test::same_bytes(extractor_->extract(v, 0.0f, m), extractor_->extract(v, 0.0f, m)));
}

TEST_F(Lavapipe, ReferenceChecksStillApplyToGpuMeshes) {
    const Volume v = test::random_field(15, 14, 13, 9);
    for (Method m : kAllMethods) EXPECT_EQ(test::watertight_problem(extractor_->extract(v, 0.0f, m)), "");
}

TEST_F(Lavapipe, BadVolumesAreRefusedBeforeTheGpuRuns) {
    Volume v = test::random_field(5, 5, 5, 1);
    v.samples[7] = std::nanf("");
    EXPECT_THROW(extractor_->extract(v, 0.0f, Method::mc), Error);
}

// The embedding path: the application makes its own instance and device and
// hands them in; vkiso uses them and destroys none of them.
TEST(AdoptedDevice, ExtractsOnTheApplicationsOwnDeviceAndLeavesItAlive) {
    VkApplicationInfo app{};
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.apiVersion = VK_API_VERSION_1_2;
    VkInstanceCreateInfo ici{};
    ici.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    ici.pApplicationInfo = &app;
    VkInstance instance = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreateInstance(&ici, nullptr, &instance), VK_SUCCESS);
    std::uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> pds(n);
    vkEnumeratePhysicalDevices(instance, &n, pds.data());
    VkPhysicalDevice lavapipe = VK_NULL_HANDLE;
    for (VkPhysicalDevice pd : pds) {
        VkPhysicalDeviceDriverProperties driver{};
        driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
        VkPhysicalDeviceProperties2 props{};
        props.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
        props.pNext = &driver;
        vkGetPhysicalDeviceProperties2(pd, &props);
        if (driver.driverID == VK_DRIVER_ID_MESA_LLVMPIPE) lavapipe = pd;
    }
    ASSERT_NE(lavapipe, VK_NULL_HANDLE);
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{};
    qci.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    qci.queueFamilyIndex = 0;  // lavapipe's one family: graphics, compute, transfer
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkDeviceCreateInfo dci{};
    dci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    VkDevice device = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreateDevice(lavapipe, &dci, nullptr, &device), VK_SUCCESS);
    VkQueue queue = VK_NULL_HANDLE;
    vkGetDeviceQueue(device, 0, 0, &queue);

    const Volume v = objects::sample_object(objects::parse_object("torus"), {48, 40, 36});
    {
        gpu::Context context(gpu::AdoptedDevice{instance, lavapipe, device, 0, queue});
        gpu::Extractor extractor(context);
        EXPECT_TRUE(test::same_bytes(extractor.extract(v, 0.0f, Method::mt6), reference::extract(v, 0.0f, Method::mt6)));
    }
    EXPECT_EQ(vkDeviceWaitIdle(device), VK_SUCCESS);  // still ours, still alive
    vkDestroyDevice(device, nullptr);
    vkDestroyInstance(instance, nullptr);
}

TEST(Devices, AskingForADeviceThatDoesNotExistIsAClearError) {
    try {
        gpu::Context context(gpu::ContextOptions{"gpu:7", false});
        if (context.info().gpu_ordinal != 7) FAIL() << "got a device that was not asked for";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("gpu:7"), std::string::npos) << e.what();
    }
    EXPECT_THROW(gpu::Context(gpu::ContextOptions{"gpu:x", false}), Error);
    EXPECT_THROW(gpu::Context(gpu::ContextOptions{"tpu", false}), Error);
}

TEST(Devices, LavapipeIsListedWithItsLimits) {
    const auto devices = gpu::list_devices();
    const auto it = std::find_if(devices.begin(), devices.end(), [](const auto& d) { return d.lavapipe; });
    ASSERT_NE(it, devices.end());
    EXPECT_TRUE(it->usable) << it->why_unusable;
    EXPECT_GE(it->subgroup_size, 4u);
    EXPECT_GT(it->max_storage_buffer_range, 0u);
}

}  // namespace
}  // namespace vkiso
