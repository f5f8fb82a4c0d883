// Label maps on lavapipe (issue 28): the label shaders (shaders/labels.glsl)
// give the bytes of the reference and the fast CPU path for every kind of
// cell, sample type and rule, read from the host in slabs or from a resident
// volume, with the validation layer silent; and the public extract_labels()
// on a Vulkan device gives the CPU's meshes, on AAL too.
#include "gpu_test_env.hpp"
#include "label_fixtures.hpp"
#include "mesh_checks.hpp"

#include <cpu/labels.hpp>
#include <gpu/testing.hpp>
#include <io/volume/volume_readers.hpp>
#include <reference/labels.hpp>
#include <vkiso/gpu.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <string>
#include <filesystem>

namespace vkiso {
namespace {

class LavapipeLabels : public ::testing::Test {
protected:
    void SetUp() override {
        context_ = std::make_unique<gpu::Context>(gpu::ContextOptions{"lavapipe", true});
        extractor_ = std::make_unique<gpu::Extractor>(*context_, std::filesystem::path());
    }
    void TearDown() override {
        extractor_.reset();
        for (const auto& m : context_->validation_messages()) ADD_FAILURE() << "validation: " << m;
    }
    // Every label of `v` but 0 on the GPU, from the host and from a resident
    // volume, against the fast CPU path (itself tested against the
    // reference in labels_test) with both rules.
    void check(const Volume& v, const char* what) {
        const std::vector<float> values = values_of(v);
        std::vector<float> labels;
        for (const float x : values)
            if (x != 0) labels.push_back(x);
        const gpu::ResidentVolume resident = extractor_->upload(v);
        for (const bool shared : {true, false}) {
            const std::vector<Mesh> cpu = cpu::extract_labels(v, values, labels, shared, 2);
            for (std::size_t l = 0; l < labels.size(); ++l) {
                EXPECT_TRUE(test::same_bytes(extractor_->extract_label(v, labels[l], shared), cpu[l]))
                    << what << " label " << labels[l] << (shared ? "" : " (own cases)") << ", from the host";
                EXPECT_TRUE(test::same_bytes(extractor_->extract_label(resident, labels[l], shared), cpu[l]))
                    << what << " label " << labels[l] << (shared ? "" : " (own cases)") << ", resident";
            }
        }
    }
    std::unique_ptr<gpu::Context> context_;
    std::unique_ptr<gpu::Extractor> extractor_;
};

// The same labels in another sample type (whole floats for f32).
Volume as_type(const Volume& v, SampleType type) {
    Volume out = Volume::of_type(type, v.nx, v.ny, v.nz);
    for (std::size_t p = 0; p < v.size(); ++p) {
        const float x = v.at(p % v.nx, p / v.nx % v.ny, p / v.nx / v.ny);
        switch (type) {
            case SampleType::i16: {
                const std::int16_t s = std::int16_t(int(x) * 300 - 900);  // negative labels, and not 0-based
                std::memcpy(static_cast<char*>(out.data()) + 2 * p, &s, 2);
                break;
            }
            case SampleType::u16: {
                const std::uint16_t s = std::uint16_t(int(x) * 1000);
                std::memcpy(static_cast<char*>(out.data()) + 2 * p, &s, 2);
                break;
            }
            case SampleType::f32: {
                const float s = x * 7.0f - 3.0f;
                std::memcpy(static_cast<char*>(out.data()) + 4 * p, &s, 4);
                break;
            }
            default: std::memcpy(static_cast<char*>(out.data()) + p, static_cast<const char*>(v.data()) + p, 1);
        }
    }
    return out;
}

TEST_F(LavapipeLabels, TouchingBoxesAndWedgesGiveTheCpuBytes) {
    check(two_boxes(), "two boxes");
    check(three_wedges(), "three wedges");
}

TEST_F(LavapipeLabels, RandomLabelsGiveTheCpuBytesInEveryCellKind) {
    // 2 to 9 labels: cells of two values, of three or more, ties on every face.
    for (std::uint32_t seed = 1; seed < 9; ++seed) check(random_labels(seed, 1 + int(seed)), "random labels");
}

TEST_F(LavapipeLabels, EverySampleTypeGivesTheCpuBytes) {
    const Volume v = random_labels(21, 5);
    for (const SampleType t : {SampleType::u8, SampleType::u16, SampleType::i16, SampleType::f32})
        check(as_type(v, t), std::string(sample_type_name(t)).c_str());
}

TEST_F(LavapipeLabels, ThinSlabsAndSmallBindingsGiveTheOneShotBytes) {
    const Volume v = random_labels(5, 6);
    const std::vector<float> values = values_of(v);
    const std::vector<float> labels = {2.0f, 5.0f};
    const std::vector<Mesh> cpu = cpu::extract_labels(v, values, labels, true, 2);
    gpu::testing::set_max_slab_points(*extractor_, v.nx * v.ny * 3);
    gpu::testing::set_mesh_part_bytes(*extractor_, 1);
    EXPECT_TRUE(test::same_bytes(extractor_->extract_label(v, 2.0f), cpu[0]));
    EXPECT_TRUE(test::same_bytes(extractor_->extract_label(v, 5.0f), cpu[1]));
    extractor_->set_texel_samples(false);  // storage reads, as on a GPU
    EXPECT_TRUE(test::same_bytes(extractor_->extract_label(v, 5.0f), cpu[1]));
}

TEST(LabelsOnAVulkanDevice, ExtractLabelsGivesTheCpuMeshesAndSaysWhereItRan) {
    const Volume v = three_wedges();
    LabelOptions options;
    options.inside = Inside::above;
    const auto cpu = extract_labels(v, options);
    options.device = "lavapipe";
    ExtractInfo info;
    const auto gpu = extract_labels(v, options, &info);
    EXPECT_EQ(info.device.find("lavapipe"), 0u) << info.device;
    ASSERT_EQ(gpu.size(), cpu.size());
    for (const auto& [label, mesh] : cpu) EXPECT_TRUE(test::same_bytes(gpu.at(label), mesh)) << "label " << label;
}

TEST(LabelsOnAVulkanDevice, AutoRunsWhereExtractWouldAndAMissingDeviceIsRefused) {
    const Volume v = two_boxes();
    ExtractInfo info;
    extract_labels(v, {.labels = {}, .device = "auto"}, &info);
    EXPECT_FALSE(info.device.empty());
    EXPECT_EQ(info.device == "cpu", !info.fallback.empty()) << info.device << ": " << info.fallback;
    EXPECT_THROW(extract_labels(v, {.labels = {}, .device = "gpu:99"}), Error);
}

constexpr const char* kAal = "/usr/share/mricron/templates/aal.nii.gz";

TEST(LabelsOnAVulkanDevice, EveryAalLabelGivesTheCpuBytes) {
    if (!std::filesystem::exists(kAal)) GTEST_SKIP() << kAal << " is absent (Debian package mricron-data)";
    const Volume v = io::read_volume(kAal);
    ExtractInfo cpu_info, gpu_info;
    const auto cpu = extract_labels(v, {}, &cpu_info);
    LabelOptions options;
    options.device = "lavapipe";
    const auto gpu = extract_labels(v, options, &gpu_info);
    ASSERT_EQ(gpu.size(), 116u);
    for (const auto& [label, mesh] : cpu) EXPECT_TRUE(test::same_bytes(gpu.at(label), mesh)) << "label " << label;
    std::printf("aal: 116 labels in %.3f s on cpu, %.3f s on %s\n", cpu_info.seconds, gpu_info.seconds, gpu_info.device.c_str());
}

}  // namespace
}  // namespace vkiso
