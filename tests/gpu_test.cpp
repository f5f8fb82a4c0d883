// The Vulkan path on lavapipe: byte-identical to the reference for every
// method, any volume size, slabbed or not, with the Khronos validation layer
// watching (any message it sends fails the test).
#include "cli_runner.hpp"
#include "gpu_test_env.hpp"
#include "denormal_fields.hpp"
#include "mesh_checks.hpp"

#include <core/samples.hpp>
#include <vk/buffer.hpp>
#include <gpu/context.hpp>
#include <gpu/extractor.hpp>
#include <gpu/pipeline_cache.hpp>
#include <gpu/slab_plan.hpp>
#include <gpu/spirv_patch.hpp>
#include <gpu/spirv_reflect.hpp>
#include <gpu/testing.hpp>
#include <vk/check.hpp>
#include <vkiso/spirv.hpp>
#include <io/volume/volume_readers.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <type_traits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <sstream>
#include <tuple>
#include <unistd.h>
#include <sys/stat.h>
#include <functional>
#include <set>

namespace vkiso {
namespace {

using test::kCacheDir;
using test::kValidation;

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
    static void expect_identical(const Volume& v, float iso, Method m, const std::string& what,
                                 gpu::Extractor* extractor = nullptr) {
        const Mesh cpu = reference::extract(v, iso, m);
        const Mesh gpu = (extractor ? extractor : extractor_.get())->extract(v, iso, m);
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

TEST_F(Lavapipe, IsTheDeviceInUse) {
    EXPECT_TRUE(kValidation);
    EXPECT_TRUE(context_->validation_enabled());
    EXPECT_TRUE(context_->info().lavapipe) << context_->info().name;
}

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

// The sparse passes: only segments whose neighbourhood straddles the iso
// are classified. Surfaces in one corner cell, everywhere, and across the
// segments' borders (x = 63 | 64, 127 | 128) must come out whole.
TEST_F(Lavapipe, SurfaceInOneCornerCellMatchesTheReference) {
    for (int corner = 0; corner < 8; ++corner) {
        Volume v;
        v.nx = 70, v.ny = 9, v.nz = 11;  // two segments a row
        v.samples.assign(v.size(), 1.0f);
        const std::size_t i = corner & 1 ? v.nx - 1 : 0, j = corner & 2 ? v.ny - 1 : 0, k = corner & 4 ? v.nz - 1 : 0;
        v.samples[v.index(i, j, k)] = -1.0f;
        for (Method m : kAllMethods) expect_identical(v, 0.0f, m, "corner " + std::to_string(corner) + " " + std::string(method_name(m)));
    }
}

TEST_F(Lavapipe, SurfaceCuttingEveryEdgeMatchesTheReference) {
    Volume v;
    v.nx = 67, v.ny = 13, v.nz = 9;
    v.samples.resize(v.size());
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) v.samples[v.index(i, j, k)] = (i + j + k) & 1 ? 1.0f : -1.5f;
    for (Method m : kAllMethods) expect_identical(v, 0.0f, m, "checkerboard " + std::string(method_name(m)));
}

TEST_F(Lavapipe, SurfacesAcrossSegmentBordersMatchTheReference) {
    for (float cx : {62.5f, 63.0f, 63.5f, 64.0f, 127.25f, 128.0f}) {
        const Volume v = test::field(150, 12, 10, [&](double i, double j, double k) {
            return glm::length(glm::vec3(float(i) - cx, float(j) - 5.5f, float(k) - 4.5f)) - 2.2f;
        });
        for (Method m : kAllMethods) expect_identical(v, 0.0f, m, "centre x " + std::to_string(cx) + " " + std::string(method_name(m)));
    }
}

// CLASSIFY visits the spans (8 points of a row) whose neighbourhood may
// hold surface, not the whole 64-point segments: a ball of radius 2 at x =
// 100 lies within the spans of x 96-103 and 104-111 of its segment, and
// its neighbourhood's reach (one sample before, two after) adds at most
// one more span a row. At every x-offset of the ball in its span, the
// result is the reference's.
TEST_F(Lavapipe, OnlyTheSpansNearTheSurfaceAreClassified) {
    for (float cx : {97.0f, 99.5f, 100.0f, 103.5f, 104.0f}) {
        const Volume v = test::field(200, 9, 8, [&](double i, double j, double k) {
            return glm::length(glm::vec3(float(i) - cx, float(j) - 4.0f, float(k) - 3.5f)) - 2.0f;
        });
        for (Method m : kAllMethods) {
            gpu::PassReport t;
            const Mesh gpu = extractor_->extract(v, 0.0f, m, &t);
            EXPECT_TRUE(test::same_bytes(gpu, reference::extract(v, 0.0f, m))) << cx << " " << method_name(m);
            EXPECT_GT(t.count("active_points"), 0u);
            EXPECT_LE(t.count("active_points"), v.ny * v.nz * 3 * 8) << cx << " " << method_name(m) << ": three spans a row at most";
        }
    }
}

// Balls around the borders of SELECT's bricks (64 segments of a plane):
// with 3 segments a row and 45 rows, a plane holds two whole bricks and one
// of 7 segments, and a brick ends inside a row. Cold, in thin slabs and
// resident, each result is the reference's.
TEST_F(Lavapipe, SurfacesAcrossBrickBordersMatchTheReference) {
    Volume v;
    v.nx = 130, v.ny = 45, v.nz = 9;
    v.samples.resize(v.size());
    const glm::vec3 balls[] = {{64.0f, 21.0f, 4.0f},    // segments 63 | 64: row 21 across bricks 0 and 1
                               {20.0f, 42.5f, 1.0f},    // rows 42 | 43: into the partial brick 2, at the first plane
                               {128.5f, 44.0f, 7.5f},   // the last segment of the last row, at the last planes
                               {100.0f, 10.0f, 4.5f}};  // inside brick 0 only
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) {
                float d = INFINITY;
                for (const glm::vec3& c : balls) d = std::min(d, glm::length(glm::vec3(float(i), float(j), float(k)) - c) - 1.6f);
                v.samples[v.index(i, j, k)] = d;
            }
    for (Method m : kAllMethods) {
        const std::string name(method_name(m));
        const Mesh want = reference::extract(v, 0.0f, m);
        ASSERT_GT(want.indices.size(), 0u) << name;
        EXPECT_TRUE(test::same_bytes(extractor_->extract(v, 0.0f, m), want)) << "cold " << name;
        gpu::testing::set_max_slab_points(*extractor_, 130 * 45 * 3);  // slabs of a plane or two
        EXPECT_TRUE(test::same_bytes(extractor_->extract(v, 0.0f, m), want)) << "thin slabs " << name;
        gpu::testing::set_max_slab_points(*extractor_, 0);
        const gpu::ResidentVolume resident = extractor_->upload(v);
        for (float iso : {0.0f, 0.5f, -0.8f})
            EXPECT_TRUE(test::same_bytes(extractor_->extract(resident, iso, m), reference::extract(v, iso, m)))
                << "resident " << name << " iso " << iso;
    }
}

// Corners equal to the iso or an ulp from it, at several magnitudes: CCL
// centres whose rounded means fall either side, which SELECT must not
// skip (its margin covers a mean that rounds past every corner).
TEST_F(Lavapipe, CentresThatRoundAcrossTheIsoMatchTheReference) {
    for (float iso : {0.1f, -3.0e5f, 1.0e-30f, 0.0f}) {
        for (std::uint32_t seed = 1; seed <= 3; ++seed) {
            Volume v = test::random_field(70, 11, 9, seed);
            for (float& s : v.samples)
                s = s > 0.3f ? std::nextafter(iso, INFINITY) : s < -0.3f ? std::nextafter(iso, -INFINITY) : iso;
            expect_identical(v, iso, Method::ccl, "near iso " + std::to_string(iso) + " seed " + std::to_string(seed));
        }
    }
}

// Samples read where they lie (host memory imported in place on lavapipe),
// from any offset into the caller's array, in every type, extremes included.
TEST_F(Lavapipe, ViewsAtAnyOffsetIntoTheCallersArrayMatchTheReference) {
    const std::size_t nx = 19, ny = 13, nz = 11, n = nx * ny * nz;
    for (SampleType type : kAllSampleTypes)
        for (std::size_t offset : {0, 1, 3}) {
            std::vector<std::byte> storage((n + offset + 8) * sample_size(type));
            VolumeView view{nx, ny, nz, glm::vec3(1.0f), glm::vec3(0.0f), type, nullptr};
            visit_sample_type(type, [&](auto tag) {
                using T = decltype(tag);
                T* s = reinterpret_cast<T*>(storage.data()) + offset;
                const double lo = std::is_same_v<T, float> ? -40.0 : double(std::numeric_limits<T>::lowest());
                const double hi = std::is_same_v<T, float> ? 40.0 : double(std::numeric_limits<T>::max());
                for (std::size_t i = 0; i < n; ++i) s[i] = T(i * 2654435761u % 7 == 0 ? hi : i % 3 == 0 ? lo : (lo + hi) / 2);
                view.data = s;
            });
            const float iso = type == SampleType::u8 ? 100.0f : type == SampleType::u16 ? 30000.0f : 0.25f;
            for (Method m : kAllMethods) {
                const Mesh gpu = extractor_->extract(view, iso, m);
                EXPECT_TRUE(test::same_bytes(gpu, reference::extract(view, iso, m)))
                    << sample_type_name(type) << " offset " << offset << " " << method_name(m);
            }
        }
}

// RANGES reads texels of 16 bytes, 4 to 16 samples each: a lone inside
// sample at every place of a block, and in rows that start anywhere in one,
// must still mark its segment active. Both ways of reading samples.
TEST_F(Lavapipe, ALoneSampleAtAnyPlaceOfATexelBlockIsFoundInEveryType) {
    for (SampleType type : kAllSampleTypes) EXPECT_TRUE(extractor_->reads_texels(type)) << sample_type_name(type);
    for (const bool texels : {true, false}) {
        extractor_->set_texel_samples(texels);
        for (SampleType type : kAllSampleTypes) {
            Volume v = Volume::of_type(type, 37, 4, 3);  // rows start 37 samples apart: every place in a block
            for (std::size_t j = 0; j < v.ny; ++j)
                for (std::size_t i = 0; i < v.nx; i += 3) {
                    visit_sample_type(type, [&](auto tag) {
                        using T = decltype(tag);
                        T* s = static_cast<T*>(v.data());
                        std::fill(s, s + v.size(), T(0));
                        s[v.index(i, j, 1)] = T(100);
                    });
                    const std::string what = std::string(sample_type_name(type)) + " at " + std::to_string(i) + "," +
                                             std::to_string(j) + (texels ? " (texels)" : " (storage)");
                    const Mesh gpu = extractor_->extract(v, 50.0f, Method::mc);
                    EXPECT_GT(gpu.triangle_count(), 0u) << what;
                    EXPECT_TRUE(test::same_bytes(gpu, reference::extract(v, 50.0f, Method::mc))) << what;
                }
        }
    }
    extractor_->set_texel_samples(true);
}

// Where a device's texel buffers cannot hold a slab's samples the passes read
// storage buffers: the same bytes, cold, at any offset into the caller's
// array, and resident.
TEST_F(Lavapipe, StorageBufferReadsMatchTheReference) {
    extractor_->set_texel_samples(false);
    for (SampleType type : kAllSampleTypes) EXPECT_FALSE(extractor_->reads_texels(type));
    for (std::uint32_t seed = 1; seed <= 2; ++seed) {
        const Volume v = test::random_field(37, 23, 19, seed);
        for (Method m : kAllMethods) expect_identical(v, 0.05f, m, "seed " + std::to_string(seed) + " " + std::string(method_name(m)));
    }
    const Volume sphere = objects::sample_object(objects::parse_object("sphere"), {41, 41, 41});
    for (Method m : kAllMethods) expect_identical(sphere, 0.0f, m, "sphere " + std::string(method_name(m)));
    for (SampleType type : kAllSampleTypes) {
        Volume v = Volume::of_type(type, 21, 17, 13);
        visit_sample_type(type, [&](auto tag) {
            using T = decltype(tag);
            T* s = static_cast<T*>(v.data());
            for (std::size_t i = 0; i < v.size(); ++i) s[i] = T(i * 2654435761u % 11 * 10);
        });
        const std::string name(sample_type_name(type));
        for (Method m : kAllMethods) expect_identical(v, 45.0f, m, name + " " + std::string(method_name(m)));
        const gpu::ResidentVolume resident = extractor_->upload(v);
        EXPECT_TRUE(test::same_bytes(extractor_->extract(resident, 35.5f, Method::mt6), reference::extract(v, 35.5f, Method::mt6)))
            << name << " resident";
    }
    extractor_->set_texel_samples(true);
}

// A GPU's CLASSIFY and GENERATE take a segment's points at once, in
// workgroups of several subgroups that add up the segment's writing points
// through shared memory (classify.comp); lavapipe's take them in turns, one
// subgroup a workgroup, unless VKISO_POINT_LANES says otherwise. The same
// bytes at every width, cold, in thin slabs and resident.
TEST_F(Lavapipe, WorkgroupsOfSeveralSubgroupsMatchTheReference) {
    const Volume sphere = objects::sample_object(objects::parse_object("sphere"), {70, 41, 23});
    for (const char* lanes : {"64", "16", "2"}) {
        ::setenv("VKISO_POINT_LANES", lanes, 1);
        gpu::Extractor wide(*context_);
        ::unsetenv("VKISO_POINT_LANES");
        const std::string at = std::string(lanes) + " lanes ";
        for (std::uint32_t seed = 1; seed <= 2; ++seed) {
            const Volume v = test::random_field(131, 9, 7, seed);  // segments full of writing points, and a partial one
            for (Method m : kAllMethods) expect_identical(v, 0.1f, m, at + "seed " + std::to_string(seed) + " " + std::string(method_name(m)), &wide);
        }
        for (Method m : kAllMethods) expect_identical(sphere, 0.0f, m, at + "sphere " + std::string(method_name(m)), &wide);
        gpu::testing::set_max_slab_points(wide, 70 * 41 * 4);
        for (Method m : kAllMethods) expect_identical(sphere, 0.0f, m, at + "thin slabs " + std::string(method_name(m)), &wide);
        gpu::testing::set_max_slab_points(wide, 0);
        const gpu::ResidentVolume resident = wide.upload(sphere);
        for (float iso : {-3.0f, 0.0f, 5.5f})
            for (Method m : kAllMethods)
                EXPECT_TRUE(test::same_bytes(wide.extract(resident, iso, m), reference::extract(sphere, iso, m)))
                    << at << "resident " << method_name(m) << " at " << iso;
    }
    for (const char* bad : {"3", "1", "0", "128", "8x", "-8"}) {
        ::setenv("VKISO_POINT_LANES", bad, 1);
        try {
            gpu::Extractor e(*context_);
            ADD_FAILURE() << "VKISO_POINT_LANES=" << bad << " was taken";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("VKISO_POINT_LANES='" + std::string(bad) + "'"), std::string::npos) << e.what();
        }
        ::unsetenv("VKISO_POINT_LANES");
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
        gpu::testing::set_max_slab_points(*extractor_, cap);
        for (Method m : kAllMethods) expect_identical(v, 0.0f, m, "cap " + std::to_string(cap) + " " + std::string(method_name(m)));
    }
    gpu::testing::set_max_slab_points(*extractor_, 0);
}

// GENERATE in parts of a few planes' mesh, each read back before the next
// is written: the one-shot bytes, alone and with thin slabs.
TEST_F(Lavapipe, MeshReadBackInPartsGivesTheOneShotResult) {
    const Volume noise = test::random_field(21, 17, 40, 6);
    const Volume sphere = objects::sample_object(objects::parse_object("noisedsph:r=9"), {23, 25, 27});
    for (std::size_t part : {std::size_t(1), std::size_t(4000), std::size_t(60000)}) {  // one plane a part, a few, many
        gpu::testing::set_mesh_part_bytes(*extractor_, part);
        for (Method m : kAllMethods) {
            expect_identical(noise, 0.0f, m, "part " + std::to_string(part) + " noise " + std::string(method_name(m)));
            expect_identical(sphere, 0.0f, m, "part " + std::to_string(part) + " noisedsph " + std::string(method_name(m)));
        }
        gpu::testing::set_max_slab_points(*extractor_, 21 * 17 * 7);
        for (Method m : kAllMethods)
            expect_identical(noise, 0.0f, m, "part " + std::to_string(part) + " thin slabs " + std::string(method_name(m)));
        gpu::testing::set_max_slab_points(*extractor_, 0);
    }
    gpu::testing::set_mesh_part_bytes(*extractor_, 0);
}

// Over lavapipe's 128 MiB storage-buffer range: must be slabbed.
TEST_F(Lavapipe, VolumeOverOneBufferBindingIsSlabbedAndMatches) {
    const std::size_t n[3] = {340, 330, 300};  // 33.7 M samples, 135 MB
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=140"), {n[0], n[1], n[2]});
    ASSERT_GT(v.size() * sizeof(float), context_->info().max_storage_buffer_range);
    gpu::PassReport times;
    const Mesh cpu = reference::extract(v, 0.0f, Method::mc);
    const Mesh gpu = extractor_->extract(v, 0.0f, Method::mc, &times);
    EXPECT_GT(times.count("slabs"), 1u);
    EXPECT_TRUE(test::same_bytes(gpu, cpu)) << first_difference(gpu, cpu);
    // Every pass by name, in the order they run, summed over the slabs.
    std::vector<std::string> names;
    for (const auto& [name, seconds] : times.passes) names.push_back(name);
    EXPECT_EQ(names, (std::vector<std::string>{"upload", "ranges", "select", "classify", "scan", "generate", "readback"}));
    if (context_->has_timestamps()) {
        EXPECT_GT(times.seconds("generate"), 0.0);
    }
}

// A real MRI scan (Debian's mricron-data, installed by scripts/install-deps.sh):
// 181x217x181 u8 with a world frame, the head surface at iso 49.5.
TEST_F(Lavapipe, RealScanMatchesTheReferenceForEveryMethod) {
    const Volume v = io::read_volume("/usr/share/mricron/templates/ch2.nii.gz");
    for (Method m : kAllMethods) expect_identical(v, 49.5f, m, "ch2 " + std::string(method_name(m)));
}

// Samples in their own type reach the device as floats (copy_as_float for
// now): the same bytes as the reference reading them, cold and resident.
TEST_F(Lavapipe, TypedVolumesMatchTheReferenceColdAndResident) {
    for (SampleType type : kAllSampleTypes) {
        Volume v = Volume::of_type(type, 21, 17, 13);
        visit_sample_type(type, [&](auto tag) {
            using T = decltype(tag);
            T* s = static_cast<T*>(v.data());
            for (std::size_t k = 0; k < v.nz; ++k)
                for (std::size_t j = 0; j < v.ny; ++j)
                    for (std::size_t i = 0; i < v.nx; ++i) s[v.index(i, j, k)] = T((i * 7 + j * 3 + k * 5) % 11 * 10);
        });
        const std::string name(sample_type_name(type));
        for (Method m : kAllMethods) expect_identical(v, 50.0f, m, name + " " + std::string(method_name(m)));
        const gpu::ResidentVolume resident = extractor_->upload(v);
        EXPECT_TRUE(test::same_bytes(extractor_->extract(resident, 45.5f, Method::ccl),
                                     reference::extract(v, 45.5f, Method::ccl)))
            << name << " resident";
    }
}

TEST_F(Lavapipe, SubgroupSizeFollowsTheVectorWidth) {
    // CI runs this suite at LP_NATIVE_VECTOR_WIDTH 128, 256 (the default on
    // AVX2) and 512: subgroups of 4, 8 and 16.
    const char* width = std::getenv("LP_NATIVE_VECTOR_WIDTH");
    if (width) {
        EXPECT_EQ(context_->info().subgroup_size, std::uint32_t(std::atoi(width) / 32));
    }
    EXPECT_GE(context_->info().subgroup_size, 4u);
}

// Alternating values along an axis: the gradient vanishes at every vertex, so
// every normal is the edge rule's (vertex_normal, shaders/lattice_math.h), on both sides.
TEST_F(Lavapipe, VanishedGradientsGiveTheReferencesEdgeNormals) {
    for (int axis = 0; axis < 3; ++axis) {
        const Volume v = test::field(11, 9, 10, [&](double i, double j, double k) {
            return float(std::fmod(axis == 0 ? i : axis == 1 ? j : k, 2.0));
        });
        for (Method m : kAllMethods) expect_identical(v, 0.5f, m, "alternating along " + std::to_string(axis) + " " + std::string(method_name(m)));
    }
}

// A view whose samples start off their type's alignment (a memory-mapped file
// at an odd offset) is refused by every device with the same message; before,
// the GPU read its samples from a truncated offset.
TEST_F(Lavapipe, SamplesNotAlignedForTheirTypeAreRefusedOnEveryDevice) {
    const std::size_t nx = 9, ny = 8, nz = 7, n = nx * ny * nz;
    for (SampleType type : {SampleType::u16, SampleType::i16, SampleType::f32})
        for (std::size_t offset = 1; offset < sample_size(type); ++offset) {
            std::vector<std::byte> storage((n + 2) * sample_size(type));
            const VolumeView view{nx, ny, nz, glm::vec3(1.0f), glm::vec3(0.0f), type, storage.data() + offset};
            for (const char* device : {"reference", "cpu", "lavapipe"}) {
                try {
                    vkiso::extract(view, ExtractOptions{Method::mc, 0.5f, device});
                    ADD_FAILURE() << device << " took " << sample_type_name(type) << " samples at offset " << offset;
                } catch (const Error& e) {
                    EXPECT_NE(std::string(e.what()).find("not a multiple of " + std::to_string(sample_size(type)) + " bytes"),
                              std::string::npos) << e.what();
                }
            }
            EXPECT_THROW(extractor_->extract(view, 0.5f, Method::mc), Error);
        }
}

TEST_F(Lavapipe, DenormalFieldsMatchTheReference) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        const Volume v = test::denormal_field(19, 14, 17, seed);
        for (Method m : kAllMethods)
            for (float iso : {0.0f, -0.0f, 1e-40f})
                expect_identical(v, iso, m, "denormals seed " + std::to_string(seed) + " " + std::string(method_name(m)));
    }
}

TEST_F(Lavapipe, SynchronizationValidationReportsAMissingBarrier) {
    // Two writes to one buffer with nothing between them: the layer must say
    // so, or the silence of every other test proves nothing.
    vk::Buffer b(*context_, 256, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    context_->submit_and_wait([&](VkCommandBuffer cmd) {
        vkCmdFillBuffer(cmd, b.handle(), 0, 256, 1);
        vkCmdFillBuffer(cmd, b.handle(), 0, 256, 2);
    });
    const auto messages = context_->take_validation_messages();
    ASSERT_FALSE(messages.empty()) << "synchronization validation is not on";
    EXPECT_NE(messages.front().find("SYNC-HAZARD-WRITE-AFTER-WRITE"), std::string::npos) << messages.front();
}

// Working buffers in device-local memory and every transfer through staging
// buffers, as on a discrete GPU: the same bytes.
TEST_F(Lavapipe, StagingBuffersAsOnADiscreteGpuGiveTheSameBytes) {
    EXPECT_TRUE(context_->maps_working_memory()) << "lavapipe's memory is unified: mapped, no staging";
    gpu::ContextOptions options{"lavapipe", true};
    options.force_staging = true;
    gpu::Context staged(options);
    ASSERT_FALSE(staged.maps_working_memory());
    gpu::Extractor extractor(staged);
    const Volume sphere = objects::sample_object(objects::parse_object("csph"), {41, 37, 45});
    const Volume noise = test::random_field(23, 29, 31, 3);
    for (Method m : kAllMethods) {
        expect_identical(sphere, 0.0f, m, "staged csph " + std::string(method_name(m)), &extractor);
        expect_identical(noise, 0.0f, m, "staged noise " + std::string(method_name(m)), &extractor);
    }
    gpu::testing::set_max_slab_points(extractor, 23 * 29 * 4);
    for (Method m : kAllMethods) expect_identical(noise, 0.0f, m, "staged thin slabs " + std::string(method_name(m)), &extractor);
    gpu::testing::set_max_slab_points(extractor, 0);
    gpu::testing::set_mesh_part_bytes(extractor, 1);  // every plane's mesh through the staging buffer on its own
    for (Method m : kAllMethods) expect_identical(noise, 0.0f, m, "staged parts " + std::string(method_name(m)), &extractor);
    gpu::testing::set_mesh_part_bytes(extractor, 0);
    // The samples in pieces through the two staging buffers in turn, the
    // last piece short (23 * 29 * 31 floats are 82,708 bytes).
    gpu::testing::set_upload_piece_bytes(extractor, 1000);
    for (Method m : kAllMethods) expect_identical(noise, 0.0f, m, "staged upload pieces " + std::string(method_name(m)), &extractor);
    expect_identical(sphere, 0.0f, Method::mc, "staged upload pieces csph", &extractor);
    const gpu::ResidentVolume resident = extractor.upload(noise);  // its chunk in pieces too
    for (Method m : {Method::mc, Method::ccl})
        EXPECT_TRUE(test::same_bytes(extractor.extract(resident, 0.25f, m), reference::extract(noise, 0.25f, m)))
            << "staged resident " << method_name(m);
    for (const auto& msg : staged.validation_messages()) ADD_FAILURE() << "validation: " << msg;
}

// A device that cannot hold the whole volume: thinner slabs, the same mesh;
// one that cannot hold one plane: a clear error.
TEST_F(Lavapipe, AFullDeviceGetsThinnerSlabsThenAClearError) {
    const Volume v = objects::sample_object(objects::parse_object("torus"), {64, 64, 64});  // 1 MiB of samples
    for (Method m : kAllMethods) {
        gpu::ContextOptions options{"lavapipe", true};
        options.memory_budget = 960 << 10;  // under the 1 MiB of samples, over one plane's needs
        gpu::Context small(options);
        gpu::Extractor extractor(small);
        gpu::PassReport times;
        const Mesh mesh = extractor.extract(v, 0.0f, m, &times);
        EXPECT_GT(times.count("slabs"), 1u) << method_name(m);
        EXPECT_TRUE(test::same_bytes(mesh, reference::extract(v, 0.0f, m))) << method_name(m);
        for (const auto& msg : small.validation_messages()) ADD_FAILURE() << "validation: " << msg;
    }
    gpu::ContextOptions options{"lavapipe", true};
    options.memory_budget = 200 << 10;  // the tables (about 187 KiB with mc33's and the labels') and little more
    gpu::Context tiny(options);
    gpu::Extractor extractor(tiny);
    try {
        extractor.extract(v, 0.0f, Method::mc);
        FAIL() << "a 200 KiB device extracted a 1 MiB volume's plane";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("not enough device memory"), std::string::npos) << e.what();
    }
}

// Every plane size, against a small binding: extracts (the same bytes) or
// fails at once with the reason. (The plan once reached 0 planes a slab and
// the slab loop never ended.)
TEST_F(Lavapipe, EveryPlaneSizeExtractsOrFailsAtOnce) {
    constexpr std::size_t binding = 96 << 10;
    gpu::testing::set_binding_limit(*extractor_, binding);
    for (std::size_t nx : {40, 47, 48, 49, 52, 60, 64, 65, 71, 72, 91}) {
        // One slab of one plane: the point words of its 3 planes' points
        // (whole segments of 64, 8 bytes each) and 7 planes of samples must
        // fit the binding.
        const std::size_t counted = (nx + 63) / 64 * 64 * 49;
        const bool fits = 3 * counted * 8 <= binding && 7 * nx * 49 * 4 <= binding;
        // A small surface, so one plane's mesh fits the small binding too.
        const Volume v = objects::sample_object(objects::parse_object("sphere:r=1.5"), {nx, 49, 5});
        const auto start = std::chrono::steady_clock::now();
        try {
            for (Method m : kAllMethods)
                expect_identical(v, 0.0f, m, "plane " + std::to_string(nx) + "x49 " + std::string(method_name(m)));
            EXPECT_TRUE(fits) << "extracted a plane of " << nx << "x49 that cannot fit";
        } catch (const Error& e) {
            EXPECT_FALSE(fits) << e.what();
            EXPECT_NE(std::string(e.what()).find("too large"), std::string::npos) << e.what();
        }
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
    }
    gpu::testing::set_binding_limit(*extractor_, 0);
}

// The first slab is planned as if its surface were sparse; a dense one is
// planned again by its count of active spans, thinner, before CLASSIFY
// (here past the working budget of a small binding: every span of a
// random field is active).
TEST_F(Lavapipe, ADenseVolumePlannedAsSparseIsPlannedAgainAndMatches) {
    gpu::testing::set_binding_limit(*extractor_, 2 << 20);  // 3 MiB of per-point buffers, 262 K points, a slab
    const Volume v = test::random_field(128, 40, 60, 5);  // 5,120 points a plane, 307 K in one slab
    for (Method m : kAllMethods) {
        gpu::PassReport t;
        const Mesh gpu = extractor_->extract(v, 0.0f, m, &t);
        EXPECT_TRUE(test::same_bytes(gpu, reference::extract(v, 0.0f, m))) << method_name(m);
        EXPECT_GE(t.count("slabs"), 2u) << method_name(m);
    }
    gpu::testing::set_binding_limit(*extractor_, 0);
}

// Cold start: a fresh extractor builds only what its method needs, and the
// pipeline cache on disk is written, read back, and ignored when foreign.
TEST_F(Lavapipe, PipelinesAreBuiltPerMethodThroughACacheOnDisk) {
    EXPECT_TRUE(kCacheDir);
    const auto dir = test::scratch_dir("pipeline-cache");
    const auto path = dir / "cache.bin";
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=5"), {16, 16, 16});
    {
        gpu::Extractor extractor(*context_, path);
        EXPECT_FALSE(extractor.pipeline_cache_loaded());
        EXPECT_EQ(extractor.pipelines_built(), 7u);  // the scan's two, neighbourhood, bricks, select, compact, totals
        extractor.extract(v, 0.0f, Method::mt6);
        EXPECT_EQ(extractor.pipelines_built(), 10u);  // and ranges, mt6's classify and generate, for f32
    }
    ASSERT_TRUE(std::filesystem::exists(path));
    {
        gpu::Extractor extractor(*context_, path);
        EXPECT_TRUE(extractor.pipeline_cache_loaded());
        EXPECT_TRUE(test::same_bytes(extractor.extract(v, 0.0f, Method::mt6), reference::extract(v, 0.0f, Method::mt6)));
    }
    std::ofstream(path, std::ios::binary | std::ios::trunc) << std::string(4096, 'x');  // another device's, or junk
    {
        gpu::Extractor extractor(*context_, path);
        EXPECT_FALSE(extractor.pipeline_cache_loaded());
        EXPECT_TRUE(test::same_bytes(extractor.extract(v, 0.0f, Method::mc), reference::extract(v, 0.0f, Method::mc)));
    }
}

// Files that are not a cache of ours (planted in a shared cache directory,
// or left by accident) are skipped with a note, never followed, read whole or
// handed to the driver, and the extraction goes on; the write after it
// leaves no temporary file behind.
TEST_F(Lavapipe, APipelineCacheFileThatIsNotARegularFileOfOursIsSkippedWithANote) {
    namespace fs = std::filesystem;
    const auto dir = test::scratch_dir("pipeline-cache-planted");
    const auto valid = dir / "valid.bin", path = dir / "cache.bin";
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=5"), {16, 16, 16});
    const Mesh expected = reference::extract(v, 0.0f, Method::mc);
    { gpu::Extractor(*context_, valid).extract(v, 0.0f, Method::mc); }
    ASSERT_GE(fs::file_size(valid), sizeof(VkPipelineCacheHeaderVersionOne));  // what each planted file copies
    {
        gpu::Extractor reread(*context_, valid);
        ASSERT_TRUE(reread.pipeline_cache_loaded());  // so a skip below is the planting's doing
        EXPECT_EQ(reread.pipeline_cache_note(), "");
    }
    auto plant_copy = [&] { fs::copy_file(valid, path, fs::copy_options::overwrite_existing); };
    struct Case {
        const char* what;
        std::function<void()> plant;
        const char* says;
    };
    const std::vector<Case> cases = {
        {"a directory", [&] { fs::create_directory(path); }, "it is a directory"},
        {"a link to a valid cache", [&] { fs::create_symlink(valid, path); }, "symbolic link"},
        {"a link to /dev/zero", [&] { fs::create_symlink("/dev/zero", path); }, "symbolic link"},
        {"a valid cache with a second hard link", [&] { fs::create_hard_link(valid, path); }, "2 hard links"},
        // Sparse: a valid header, then a hole past the cap (a 2 GB one reads the same way).
        {"a valid header in a file over the cap", [&] {
             plant_copy();
             fs::resize_file(path, gpu::kMaxCacheBytes + 1);
         }, "more than the"},
        {"another user's valid cache", [&] {
             plant_copy();
             ASSERT_EQ(::chown(path.c_str(), 65534, 65534), 0) << "the test needs to run as root for this case";
         }, "another user (uid 65534)"},
    };
    for (const Case& c : cases) {
        if (std::string(c.what) == "another user's valid cache" && ::geteuid() != 0) continue;
        fs::remove_all(path);
        c.plant();
        {
            gpu::Extractor extractor(*context_, path);
            EXPECT_FALSE(extractor.pipeline_cache_loaded()) << c.what;
            EXPECT_NE(extractor.pipeline_cache_note().find("pipeline cache " + path.string() + " skipped: "),
                      std::string::npos) << c.what << ": " << extractor.pipeline_cache_note();
            EXPECT_NE(extractor.pipeline_cache_note().find(c.says), std::string::npos)
                << c.what << ": " << extractor.pipeline_cache_note();
            EXPECT_TRUE(test::same_bytes(extractor.extract(v, 0.0f, Method::mc), expected)) << c.what;
        }
        for (const auto& e : fs::directory_iterator(dir))
            EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << c.what << ": " << e.path();
        EXPECT_TRUE(fs::exists(valid)) << c.what;
    }
    fs::remove_all(path);
    // Through a link to a file, the cache written afterwards replaced the
    // link and left the file it named alone.
    EXPECT_GE(fs::file_size(valid), sizeof(VkPipelineCacheHeaderVersionOne));
}

// The command line with a FIFO or a link to /dev/zero where its cache file
// goes: the extraction ends (a FIFO once made it wait for a writer forever)
// and says on stderr that the cache was skipped; under `ulimit -f 0` (below
// any cache's size: lavapipe's is its 32-byte header), the cache is not
// written and the run neither dies of SIGXFSZ nor leaves a temporary file.
TEST_F(Lavapipe, TheCommandLineSkipsABadPipelineCacheWithANoteAndNeverDiesWritingIt) {
    namespace fs = std::filesystem;
    const auto dir = test::scratch_dir("pipeline-cache-cli");
    const std::string name = gpu::PipelineCache::default_path(*context_).filename().string();
    const auto path = dir / name;
    const std::string extract = "timeout 120 env VKISO_PIPELINE_CACHE=" + dir.string() + " " + test::cli_path() +
                                " extract --object sphere:r=5 --grid 16 --device lavapipe";
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    auto r = test::run_shell(extract + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;  // 124: it waited on the FIFO
    EXPECT_NE(r.err.find("vkiso: note: pipeline cache " + path.string() + " skipped: it is a FIFO"), std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("\"triangles\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"notes\":[\"pipeline cache " + path.string() + " skipped: it is a FIFO"), std::string::npos)
        << r.out;

    fs::remove(path);
    fs::create_symlink("/dev/zero", path);
    r = test::run_shell(extract + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("skipped: it is a symbolic link"), std::string::npos) << r.err;

    // A cache written afresh, to learn its size; then one run under a file-size limit below it.
    fs::remove(path);
    r = test::run_shell(extract + " >/dev/null");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::is_regular_file(path));
    ASSERT_GT(fs::file_size(path), 0u);
    fs::remove(path);
    // The validation layer's and Mesa's own shader caches would meet the limit too: off for this run.
    r = test::run_shell("ulimit -f 0; env -u VKISO_VALIDATION MESA_SHADER_CACHE_DISABLE=true " + extract + " >/dev/null");
    EXPECT_EQ(r.exit_code, 0) << r.err;  // 153: SIGXFSZ
    EXPECT_FALSE(fs::exists(path));
    for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}

// Uploaded once, extracted at many iso-values and methods: each result is
// the cold extraction's at that iso, in one chunk or in several.
TEST_F(Lavapipe, AResidentVolumeGivesTheColdResultAtEveryIso) {
    const Volume v = objects::sample_object(objects::parse_object("noisedsph:r=12"), {33, 31, 35});
    for (std::size_t cap : {std::size_t(0), std::size_t(33 * 31 * 4 * 16)}) {  // whole, or chunks of 10 planes
        gpu::testing::set_binding_limit(*extractor_, cap);
        const gpu::ResidentVolume resident = extractor_->upload(v);
        EXPECT_EQ(resident.chunk_count() > 1, cap != 0);
        for (float iso : {-4.0f, -0.5f, 0.0f, 1.25f, 6.0f})
            for (Method m : kAllMethods)
                EXPECT_TRUE(test::same_bytes(extractor_->extract(resident, iso, m), reference::extract(v, iso, m)))
                    << "iso " << iso << " " << method_name(m) << " cap " << cap;
    }
    gpu::testing::set_binding_limit(*extractor_, 0);
    Volume bad = v;
    bad.samples[5] = std::nanf("");
    EXPECT_THROW(extractor_->upload(bad), Error);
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

// vkiso::Device, made and prepared before any volume exists (vkiso extract
// reads its samples after set-up), then given volumes of other types and
// methods too: every mesh is the reference's, and set-up only grows.
TEST(Devices, APreparedDeviceExtractsVolumesOfEveryTypeOnOneSetUp) {
    Device device("lavapipe");
    EXPECT_EQ(device.label(), "lavapipe");
    EXPECT_TRUE(device.fallback().empty());
    device.prepare(Method::mc, SampleType::u8);
    double setup = 0;
    for (SampleType type : {SampleType::u8, SampleType::f32, SampleType::i16})
        for (Method m : {Method::mc, Method::mt6}) {
            Volume v = Volume::of_type(type, 19, 14, 11);
            visit_sample_type(type, [&](auto tag) {
                using T = decltype(tag);
                T* s = static_cast<T*>(v.data());
                for (std::size_t i = 0; i < v.size(); ++i) s[i] = T(i * 37 % 101);
            });
            ExtractOptions options;
            options.method = m;
            options.iso = 50.0f;
            options.device = "cpu";  // not read: the device extracts
            ExtractInfo info;
            const Mesh mesh = device.extract(v, options, &info);
            const std::string what = std::string(sample_type_name(type)) + " " + std::string(method_name(m));
            EXPECT_EQ(info.device, "lavapipe") << what;
            EXPECT_GT(mesh.triangle_count(), 0u) << what;
            EXPECT_TRUE(test::same_bytes(mesh, reference::extract(v, 50.0f, m))) << what;
            EXPECT_GE(info.setup_seconds, setup) << what;
            setup = info.setup_seconds;
        }
    EXPECT_THROW(Device("tpu"), Error);
    EXPECT_EQ(Device("cpu").label(), "cpu");
    EXPECT_EQ(Device("reference").label(), "reference");
}

// Slab planning for devices this machine does not have.
TEST(SlabPlan, NoScanSumCanWrapOnATwoGiBBinding) {
    const gpu::SlabLimits nvidia{std::uint64_t(1) << 31, 65535, 0};
    for (Method m : kAllMethods)
        for (std::uint64_t side : {64, 512, 1000, 2048, 4096, 8192}) {
            const gpu::PerPoint most = gpu::per_point_maximum(m);
            const std::uint64_t per_point = std::max(most.vertices, 3 * most.triangles);
            try {
                const std::uint64_t planes = gpu::max_planes_per_slab(nvidia, side, side, m, "test");
                const std::uint64_t scanned = (planes + 2) * side * side + 1;
                EXPECT_LE(scanned * per_point, std::uint64_t(UINT32_MAX)) << method_name(m) << " " << side;
                EXPECT_LE((scanned - 1) * 8, nvidia.binding_bytes);
                EXPECT_LE((planes + 6) * side * side * 4, nvidia.binding_bytes);
            } catch (const Error& e) {  // refused only where one plane's sums could wrap
                EXPECT_GT(3 * side * side * per_point, std::uint64_t(UINT32_MAX)) << e.what();
                EXPECT_NE(std::string(e.what()).find("wrap"), std::string::npos) << e.what();
            }
        }
}

TEST(SlabPlan, EveryPlaneSizeGetsAtLeastOnePlaneOrAClearError) {
    const gpu::SlabLimits lavapipe{128 << 20, 65535, 0};
    for (std::uint64_t points = 1000; points < 8'000'000; points = points * 11 / 10 + 7) {
        try {
            const std::uint64_t planes = gpu::max_planes_per_slab(lavapipe, points, 1, Method::mc, "lavapipe");
            EXPECT_GE(planes, 1u);
            EXPECT_LE((planes + 6) * points * 4, lavapipe.binding_bytes);
        } catch (const Error& e) {
            EXPECT_GT(7 * points * 4, lavapipe.binding_bytes) << e.what();
        }
    }
}

// The working-memory preference: slabs as thick as the density of active
// points allows, at least a sixty-fourth of each plane assumed active, never
// below one plane nor past the device's bound.
TEST(SlabPlan, WorkingBytesGiveSlabsByTheActivePoints) {
    const std::uint64_t counted = 256 * 256, mib = 1 << 20;
    EXPECT_EQ(gpu::planes_within(12 * mib, counted, double(counted), 506), 14u);      // every point active: 16 extended planes
    EXPECT_EQ(gpu::planes_within(12 * mib, counted, counted / 2.0, 506), 30u);        // half of them
    EXPECT_EQ(gpu::planes_within(12 * mib, counted, 0.0, 506), 506u);                 // none yet: a 64th assumed (1022)
    EXPECT_EQ(gpu::planes_within(12 * mib, counted, 0.0, 2000), 1022u);
    EXPECT_EQ(gpu::planes_within(12 * mib, counted, counted / 16.0, 2000), 254u);     // a sixteenth
    EXPECT_EQ(gpu::planes_within(16 * mib, counted, 0.0, 50), 50u);                   // the device's bound
    EXPECT_EQ(gpu::planes_within(1 * mib, counted, double(counted), 253), 1u);        // not one plane's worth: one
    EXPECT_EQ(gpu::planes_within(16 * mib, counted, 0.0, 0), 1u);
}

// run() keeps a slab's per-point buffers within a binding by its count of
// active points, so only a slab of one plane must fit every point's words;
// record(), which counts nothing on the host, must fit them all. Either
// way the list of active spans has room for every span (2 bytes a point),
// which bounds a slab of 1-byte samples before they do.
TEST(SlabPlan, OnlyRecordBoundsASlabByTheWordsOfEveryPoint) {
    const gpu::SlabLimits lavapipe{128 << 20, 65535, 0};
    EXPECT_EQ(gpu::max_planes_per_slab(lavapipe, 256, 256, Method::mc, "lavapipe", 1, gpu::PointBuffers::every_point), 254u);
    EXPECT_EQ(gpu::max_planes_per_slab(lavapipe, 256, 256, Method::mc, "lavapipe", 1, gpu::PointBuffers::active_points), 1022u);
    EXPECT_EQ(gpu::max_planes_per_slab(lavapipe, 256, 256, Method::mc, "lavapipe", 4, gpu::PointBuffers::active_points), 506u);
    // A plane whose three planes of words overflow a binding is refused either way.
    for (const auto buffers : {gpu::PointBuffers::every_point, gpu::PointBuffers::active_points})
        EXPECT_THROW(gpu::max_planes_per_slab(lavapipe, 4096, 4096, Method::mc, "lavapipe", 1, buffers), Error);
}

TEST(Limits, LavapipeMeetsThemAndAShortOneIsNamed) {
    gpu::Context context(gpu::ContextOptions{"lavapipe", false});
    EXPECT_EQ(gpu::missing_limit(context.limits()), "");
    VkPhysicalDeviceLimits limits = context.limits();
    limits.maxComputeWorkGroupInvocations = 64;
    EXPECT_NE(gpu::missing_limit(limits).find("maxComputeWorkGroupInvocations is 64"), std::string::npos);
    limits = context.limits();
    limits.maxPushConstantsSize = 64;
    EXPECT_NE(gpu::missing_limit(limits).find("maxPushConstantsSize"), std::string::npos);
}

// The DenormPreserve edit, for devices that offer it (lavapipe does not):
// every shader, edited, is still valid SPIR-V for Vulkan 1.2.
TEST(SpirvPatch, EveryShaderWithDenormPreserveIsValidSpirv) {
    const auto dir = test::scratch_dir("spirv");
    auto check = [&](const char* name, std::span<const std::uint32_t> words) {
        const auto patched = gpu::with_denorm_preserve(words);
        EXPECT_EQ(patched.size(), words.size() + 6) << name;  // a capability and an execution mode
        const auto path = dir / (std::string(name) + ".spv");
        std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(patched.data()),
                                                    std::streamsize(patched.size() * 4));
        const std::string cmd = "spirv-val --target-env vulkan1.2 " + path.string() + " 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << name;
    };
    check("classify_mc", gpu::spirv::classify_mc);
    check("generate_ccl", gpu::spirv::generate_ccl);
    check("scan_blocks", gpu::spirv::scan_blocks);
    check("scan_add", gpu::spirv::scan_add);
    EXPECT_THROW(gpu::with_denorm_preserve(std::vector<std::uint32_t>{1, 2, 3}), Error);
}

// A pass's descriptor layout is what its shader uses, read from its SPIR-V:
// each binding with the kind config.h gives its id, and none that the
// shader declares (bindings.glsl declares them all) but never reads.
TEST(SpirvReflect, EachPassBindsWhatItsShaderUsesWithTheKindConfigGivesIt) {
    const std::set<std::uint32_t> texels = {VKISO_BINDING_TABLES,          VKISO_BINDING_SAMPLE_TEXELS,
                                            VKISO_BINDING_SAMPLE_BLOCKS,   VKISO_BINDING_RANGE_TEXELS,
                                            VKISO_BINDING_NEIGHBOURHOOD_TEXELS, VKISO_BINDING_POINT_WORDS_TEXELS,
                                            VKISO_BINDING_BATCH_PREFIX_TEXELS,  VKISO_BINDING_LIST_TEXELS,
                                            VKISO_BINDING_SEGMENT_RANK_TEXELS,  VKISO_BINDING_SURFACE_TEXELS};
    const auto ids = [](std::span<const std::uint32_t> spirv) {
        std::set<std::uint32_t> out;
        for (const gpu::ShaderBinding& b : gpu::shader_bindings(spirv)) out.insert(b.binding);
        return out;
    };
    for (const auto& [name, spirv] : std::vector<std::pair<const char*, std::span<const std::uint32_t>>>{
             {"ranges", gpu::spirv::ranges},   {"neighbourhood", gpu::spirv::neighbourhood}, {"bricks", gpu::spirv::bricks},
             {"select", gpu::spirv::select},   {"compact", gpu::spirv::compact},             {"totals", gpu::spirv::totals},
             {"classify_mc", gpu::spirv::classify_mc}, {"generate_ccl", gpu::spirv::generate_ccl}}) {
        const auto bindings = gpu::shader_bindings(spirv);
        EXPECT_FALSE(bindings.empty()) << name;
        for (const gpu::ShaderBinding& b : bindings) {
            EXPECT_EQ(b.set, 0u) << name;
            EXPECT_EQ(b.type, texels.count(b.binding) ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)
                << name << " binding " << b.binding;
        }
    }
    // TOTALS reads the surface list and writes the plane counts and the draw
    // command; it reads no samples, tables or texels.
    const auto totals = ids(gpu::spirv::totals);
    EXPECT_TRUE(totals.count(VKISO_BINDING_SURFACE) && totals.count(VKISO_BINDING_TOTALS) && totals.count(VKISO_BINDING_INDIRECT));
    for (const std::uint32_t t : texels) EXPECT_FALSE(totals.count(t)) << t;
    EXPECT_FALSE(totals.count(VKISO_BINDING_SAMPLES));
    // RANGES reads samples both ways (a specialization constant picks one)
    // and writes ranges; GENERATE writes vertices and indices, CLASSIFY none.
    const auto ranges = ids(gpu::spirv::ranges);
    EXPECT_TRUE(ranges.count(VKISO_BINDING_SAMPLES) && ranges.count(VKISO_BINDING_SAMPLE_TEXELS) && ranges.count(VKISO_BINDING_RANGES));
    EXPECT_TRUE(ids(gpu::spirv::generate_mc).count(VKISO_BINDING_VERTICES));
    EXPECT_FALSE(ids(gpu::spirv::classify_mc).count(VKISO_BINDING_VERTICES));
    const auto scan = gpu::shader_bindings(gpu::spirv::scan_blocks);
    ASSERT_EQ(scan.size(), std::size_t(VKISO_SCAN_BINDINGS));
    EXPECT_EQ(scan[VKISO_SCAN_BINDING_DATA_TEXELS].type, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER);
    EXPECT_THROW(gpu::shader_bindings(std::vector<std::uint32_t>{1, 2, 3, 4, 5}), Error);
}

// Without a Vulkan driver, auto falls back to the CPU and says so; an
// explicit lavapipe fails clearly.
TEST(NoDriver, AutoFallsBackToTheCpuAndSaysSo) {
    const std::string none = "VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json ";
    const char* cli = std::getenv("VKISO_CLI");
    ASSERT_NE(cli, nullptr);
    const auto dir = test::scratch_dir("nodriver");
    const std::string out = (dir / "out.txt").string(), err = (dir / "err.txt").string();
    auto run = [&](const std::string& args) {
        const int status = std::system((none + cli + " " + args + " >" + out + " 2>" + err).c_str());
        std::ifstream o(out), e(err);
        std::stringstream os, es;
        os << o.rdbuf();
        es << e.rdbuf();
        return std::tuple{WEXITSTATUS(status), os.str(), es.str()};
    };
    auto [code, stdout_text, stderr_text] = run("extract --object sphere --grid 24 --device auto --json -q");
    EXPECT_EQ(code, 0) << stderr_text;
    EXPECT_NE(stdout_text.find("\"device\":\"cpu\""), std::string::npos) << stdout_text;
    EXPECT_NE(stdout_text.find("\"device_fallback\""), std::string::npos) << stdout_text;
    EXPECT_NE(stderr_text.find("falling back to cpu"), std::string::npos) << stderr_text;
    std::tie(code, stdout_text, stderr_text) = run("extract --object sphere --grid 24 --device lavapipe");
    EXPECT_NE(code, 0);
    EXPECT_TRUE(test::one_line(stderr_text)) << stderr_text;
    EXPECT_NE(stderr_text.find("Vulkan"), std::string::npos) << stderr_text;
}

TEST(Cli, APlaneTooLargeForLavapipeFailsAtOnce) {
    const auto start = std::chrono::steady_clock::now();
    const auto r = test::run_cli("extract --object sphere:r=1 --grid 2190,2190,2 --device lavapipe -q");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("too large"), std::string::npos) << r.err;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 60.0);
}

}  // namespace
}  // namespace vkiso
