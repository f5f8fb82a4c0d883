// Smoothing on the device (issue 30, gpu::Extractor::smooth): on lavapipe,
// Taubin and windowed-sinc smoothing of a mesh that never leaves the device
// give the bytes of vkiso::smooth_taubin and smooth_windowed_sinc on the
// host's copy of the same mesh (the sampled sphere, the sombrero cut by the
// grid's faces, ch2), recorded into the caller's command buffer or through
// the resident path, with the validation layer, synchronization validation
// included, silent; and vkiso extract --device lavapipe --smooth N writes
// --device cpu's file.
#include "cli_runner.hpp"
#include "gpu_test_env.hpp"
#include "mesh_checks.hpp"

#include <io/volume/volume_readers.hpp>
#include <objects/objects.hpp>
#include <vkiso/gpu.hpp>
#include <vkiso/post.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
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
    Mesh cpu_smoothed(const gpu::ResidentVolume& resident, float iso, Method m, const SincOptions& o, const GridFaces* faces) {
        Mesh mesh = extractor_->extract(resident, iso, m);
        smooth_windowed_sinc(mesh, o, faces);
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

TEST_F(LavapipeSmooth, WindowedSincOnTheDeviceGivesTheCpusBytes) {
    const Volume sphere = objects::sample_object(objects::parse_object("sphere"), {64, 64, 64});
    const Volume sombrero = objects::sample_object(objects::parse_object("sombrero"), {40, 40, 40});
    for (const Volume* v : {&sphere, &sombrero}) {
        const gpu::ResidentVolume resident = extractor_->upload(*v);
        const GridFaces faces = grid_faces(*v);
        for (const Method m : {Method::mc, Method::mt6}) {
            for (const SincOptions o : {SincOptions{1}, SincOptions{2}, SincOptions{20}, SincOptions{9, 0.3}}) {
                const Mesh gpu = extractor_->extract_smoothed(resident, 0.0f, m, o, &faces);
                ASSERT_GT(gpu.triangle_count(), 0u);
                EXPECT_TRUE(test::same_bytes(gpu, cpu_smoothed(resident, 0.0f, m, o, &faces)))
                    << (v == &sphere ? "sphere " : "sombrero ") << method_name(m) << ", " << o.iterations << " iterations, pass band "
                    << o.pass_band;
            }
        }
    }
}

TEST_F(LavapipeSmooth, WindowedSincOnTheDeviceGivesTheCpusBytesOnCh2) {
    const std::filesystem::path ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
    if (!std::filesystem::exists(ch2)) GTEST_SKIP() << ch2 << " is not installed";
    const Volume v = io::read_volume(ch2);
    const gpu::ResidentVolume resident = extractor_->upload(v);
    const GridFaces faces = grid_faces(v);
    const SincOptions o{20};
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

    // Windowed sinc into the same buffers, after Taubin's in the frame before.
    const SincOptions sinc{6};
    const Mesh expected_sinc = extractor_->extract_smoothed(resident, 0.0f, Method::mc, sinc, &faces);
    context_->submit_and_wait([&](VkCommandBuffer cmd) {
        extractor_->record(cmd, resident, 0.0f, Method::mc, out.target());
        extractor_->smooth(cmd, out.target(), sinc, &faces);
    });
    EXPECT_TRUE(test::same_bytes(extractor_->read_mesh(out.target()), expected_sinc));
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
    EXPECT_THROW(context_->submit_and_wait([&](VkCommandBuffer cmd) { extractor_->smooth(cmd, small.target(), SincOptions{3, 2.0}); }),
                 Error);
    context_->submit_and_wait([&](VkCommandBuffer cmd) {
        extractor_->record(cmd, resident, 0.0f, Method::mc, small.target());
        extractor_->smooth(cmd, small.target(), TaubinOptions{4});
    });
    EXPECT_EQ(extractor_->read_status(small.target()).overflow, 1u);
    EXPECT_TRUE(extractor_->read_mesh(small.target()).positions.empty());
}

// The command line: with smoothing the first step after extracting, a
// Vulkan device smooths on the device (its --json says so) and writes the
// file --device cpu writes, with decimation after it on the host too.
TEST(LavapipeSmoothCli, SmoothingOnTheDeviceWritesTheCpusFile) {
    const auto dir = test::scratch_dir("gpu-smooth-cli");
    auto bytes = [](const std::filesystem::path& p) {
        std::ifstream f(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), {});
    };
    for (const char* steps : {"--smooth 10", "--smooth-sinc 12:0.2 --decimate 0.5"}) {
        for (const char* device : {"cpu", "lavapipe"}) {
            const test::CliResult r = test::run_cli(std::string("extract --object noisedsph --method mt6 -q --json --device ") + device +
                                                    " " + steps + " -o " + (dir / (std::string(device) + ".ply")).string());
            ASSERT_EQ(r.exit_code, 0) << r.err;
            const bool on_device = r.out.find("smoothed on the device") != std::string::npos;
            EXPECT_EQ(on_device, std::string(device) == "lavapipe") << device << " " << steps << ": " << r.out;
        }
        EXPECT_EQ(bytes(dir / "cpu.ply"), bytes(dir / "lavapipe.ply")) << steps;
        EXPECT_GT(bytes(dir / "cpu.ply").size(), 1000u);
    }
}

}  // namespace
}  // namespace vkiso
