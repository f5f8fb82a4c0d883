// Smoothing on the device (issue 30, gpu::Extractor::smooth): on lavapipe,
// Taubin smoothing of a mesh that never leaves the device gives the bytes of
// vkiso::smooth_taubin on the host's copy of the same mesh (the sampled
// sphere, the sombrero cut by the grid's faces, ch2), recorded into the
// caller's command buffer or through the resident path, with the
// validation layer, synchronization validation included, silent.
#include "gpu_test_env.hpp"
#include "mesh_checks.hpp"

#include <io/volume/volume_readers.hpp>
#include <objects/objects.hpp>
#include <vkiso/gpu.hpp>
#include <vkiso/post.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

namespace vkiso {
namespace {

class LavapipeSmooth : public ::testing::Test {
protected:
    void SetUp() override {
        context_ = std::make_unique<gpu::Context>(gpu::ContextOptions{"lavapipe", true});
        extractor_ = std::make_unique<gpu::Extractor>(*context_, std::filesystem::path());
        ASSERT_TRUE(context_->validation_enabled());
    }
    void TearDown() override {
        extractor_.reset();
        for (const auto& m : context_->validation_messages()) ADD_FAILURE() << "validation: " << m;
    }
    // The CPU's smoothing of the GPU's mesh of `v`.
    Mesh cpu_smoothed(const gpu::ResidentVolume& resident, float iso, Method m, const TaubinOptions& o, const GridFaces* faces) {
        Mesh mesh = extractor_->extract(resident, iso, m);
        smooth_taubin(mesh, o, faces);
        return mesh;
    }
    std::unique_ptr<gpu::Context> context_;
    std::unique_ptr<gpu::Extractor> extractor_;
};

TEST_F(LavapipeSmooth, TaubinOnTheDeviceGivesTheCpusBytesOnTheSampledSphere) {
    const Volume v = objects::sample_object(objects::parse_object("sphere"), {64, 64, 64});
    const gpu::ResidentVolume resident = extractor_->upload(v);
    const GridFaces faces = grid_faces(v);
    for (const Method m : {Method::mc, Method::mt6, Method::ccl}) {
        for (const unsigned iterations : {1u, 10u}) {
            const TaubinOptions o{iterations};
            const Mesh cpu = cpu_smoothed(resident, 0.0f, m, o, &faces);
            const Mesh gpu = extractor_->extract_smoothed(resident, 0.0f, m, o, &faces);
            ASSERT_GT(gpu.triangle_count(), 0u);
            EXPECT_TRUE(test::same_bytes(gpu, cpu)) << method_name(m) << ", " << iterations << " iterations";
            const Mesh extracted = extractor_->extract(resident, 0.0f, m);
            EXPECT_EQ(gpu.indices, extracted.indices);  // smoothing moves vertices only
            EXPECT_FALSE(test::same_bytes(gpu, extracted)) << "nothing moved";
        }
    }
}

TEST_F(LavapipeSmooth, VerticesOnTheGridsFacesStayOnThemAsOnTheCpu) {
    // The sombrero leaves the grid through four of its faces; other options
    // than the defaults, and no faces at all.
    const Volume v = objects::sample_object(objects::parse_object("sombrero"), {40, 40, 40});
    const gpu::ResidentVolume resident = extractor_->upload(v);
    const GridFaces faces = grid_faces(v);
    for (const Method m : {Method::mc, Method::mt5}) {
        const TaubinOptions o{7, 0.33, 0.05};
        EXPECT_TRUE(test::same_bytes(extractor_->extract_smoothed(resident, 0.0f, m, o, &faces), cpu_smoothed(resident, 0.0f, m, o, &faces)))
            << method_name(m);
        EXPECT_TRUE(test::same_bytes(extractor_->extract_smoothed(resident, 0.0f, m, o, nullptr), cpu_smoothed(resident, 0.0f, m, o, nullptr)))
            << method_name(m) << ", no faces";
    }
}

TEST_F(LavapipeSmooth, TaubinOnTheDeviceGivesTheCpusBytesOnCh2) {
    const std::filesystem::path ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
    if (!std::filesystem::exists(ch2)) GTEST_SKIP() << ch2 << " is not installed";
    const Volume v = io::read_volume(ch2);
    const gpu::ResidentVolume resident = extractor_->upload(v);
    const GridFaces faces = grid_faces(v);
    const TaubinOptions o{20};
    EXPECT_TRUE(test::same_bytes(extractor_->extract_smoothed(resident, 49.5f, Method::mc, o, &faces),
                                 cpu_smoothed(resident, 49.5f, Method::mc, o, &faces)));
}

// record() and smooth() into the caller's command buffer, into buffers it
// drew from: the resident path's mesh, the draw command unchanged.
TEST_F(LavapipeSmooth, RecordedSmoothingGivesTheResidentPathsBuffers) {
    const Volume v = objects::sample_object(objects::parse_object("torus"), {41, 37, 33});
    const gpu::ResidentVolume resident = extractor_->upload(v);
    const GridFaces faces = grid_faces(v);
    const TaubinOptions o{5};
    const Mesh expected = extractor_->extract_smoothed(resident, 0.0f, Method::mc, o, &faces);
    ASSERT_GT(expected.triangle_count(), 0u);
    // More room than the mesh needs: the smoothing reads its counts on the device.
    gpu::DrawBuffers out = extractor_->allocate(expected.vertex_count() + 100, expected.triangle_count() + 50,
                                                VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT |
                                                    VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
    for (int frame = 0; frame < 2; ++frame)  // twice: the second reuses the smoother's buffers
        context_->submit_and_wait([&](VkCommandBuffer cmd) {
            extractor_->record(cmd, resident, 0.0f, Method::mc, out.target());
            extractor_->smooth(cmd, out.target(), o, &faces);
        });
    EXPECT_TRUE(test::same_bytes(extractor_->read_mesh(out.target()), expected));
    const gpu::DrawStatus s = extractor_->read_status(out.target());
    EXPECT_EQ(s.overflow, 0u);
    EXPECT_EQ(s.vertices, expected.vertex_count());
    EXPECT_EQ(s.triangles, expected.triangle_count());
}

// A mesh that overflowed its target is left as record() left it, and options
// out of range are refused as the CPU refuses them.
TEST_F(LavapipeSmooth, AnOverflowedTargetIsLeftAloneAndBadOptionsAreErrors) {
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=9"), {29, 29, 29});
    const gpu::ResidentVolume resident = extractor_->upload(v);
    gpu::DrawBuffers small = extractor_->allocate(10, 10, 0);
    EXPECT_THROW(context_->submit_and_wait([&](VkCommandBuffer cmd) { extractor_->smooth(cmd, small.target(), TaubinOptions{3, 1.5}); }),
                 Error);
    EXPECT_THROW(context_->submit_and_wait([&](VkCommandBuffer cmd) { extractor_->smooth(cmd, small.target(), TaubinOptions{3, 0.5, 2.5}); }),
                 Error);
    context_->submit_and_wait([&](VkCommandBuffer cmd) {
        extractor_->record(cmd, resident, 0.0f, Method::mc, small.target());
        extractor_->smooth(cmd, small.target(), TaubinOptions{4});
    });
    EXPECT_EQ(extractor_->read_status(small.target()).overflow, 1u);
    EXPECT_TRUE(extractor_->read_mesh(small.target()).positions.empty());
}

}  // namespace
}  // namespace vkiso
