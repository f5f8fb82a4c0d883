// Finite input gives finite output: Volume::validate and validate_iso refuse
// what the extractors' float arithmetic could overflow (vkiso.hpp's bounds),
// and everything inside the bounds meshes to finite positions and normals.
// Sizes from outside go through checked arithmetic and one memory check.
#include "child_process.hpp"

#include <core/sizes.hpp>
#include <reference/reference.hpp>
#include <vkiso/vkiso.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace vkiso {
namespace {

float above(float v) { return std::nextafter(v, std::numeric_limits<float>::infinity()); }

// A random volume whose samples, gradients and coordinates each come close to
// their bound (within a factor drawn from [0.5, 1)), in random combinations.
Volume extreme_volume(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto near = [&](double bound) { return bound * (0.5 + 0.499 * unit(rng)); };
    auto sign = [&] { return unit(rng) < 0.5 ? -1.0 : 1.0; };
    Volume v;
    v.nx = 3 + rng() % 5;
    v.ny = 3 + rng() % 5;
    v.nz = 2 + rng() % 5;
    const std::size_t n[3] = {v.nx, v.ny, v.nz};
    for (int a = 0; a < 3; ++a) {
        // Spacing anywhere from 2^-120 up to what the coordinate bound allows.
        const double top = std::log2(kMaxCoordinate / double(n[a] - 1));
        const double s = std::exp2(-120.0 + (top + 120.0) * unit(rng)) * 0.999;
        v.spacing[a] = float(s);
        const double room = kMaxCoordinate - double(v.spacing[a]) * double(n[a] - 1);
        v.origin[a] = float(sign() * room * (unit(rng) < 0.3 ? 0.0 : 0.999 * unit(rng)));
    }
    const double smallest = std::min({double(v.spacing.x), double(v.spacing.y), double(v.spacing.z)});
    const double range = std::min(near(kMaxGradient * smallest), double(kMaxSample));
    const double centre = sign() * (unit(rng) < 0.5 ? near(double(kMaxSample) - range / 2) : 0.0);
    v.samples.resize(v.size());
    for (float& s : v.samples) s = float(centre + range * (unit(rng) - 0.5));
    return v;
}

bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

TEST(ExtremeFields, InsideTheBoundsMeshToFinitePositionsAndUnitOrZeroNormals) {
    std::mt19937_64 rng(2024);
    std::size_t triangles = 0, volumes = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const Volume v = extreme_volume(rng);
        try {
            v.validate();
        } catch (const Error&) {
            continue;  // float rounding of the samples took this one just past a bound
        }
        ++volumes;
        // An iso between two samples (sometimes equal to one) cuts the field.
        const float a = v.samples[rng() % v.size()], b = v.samples[rng() % v.size()];
        const float iso = trial % 4 == 0 ? a : float(0.5 * (double(a) + double(b)));
        for (Method m : kAllMethods) {
            const Mesh mesh = reference::extract(v, iso, m);
            triangles += mesh.triangle_count();
            for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
                ASSERT_TRUE(finite(mesh.positions[i])) << "trial " << trial << " " << method_name(m);
                ASSERT_TRUE(finite(mesh.normals[i])) << "trial " << trial << " " << method_name(m);
                const float length = std::sqrt(glm::dot(mesh.normals[i], mesh.normals[i]));
                ASSERT_TRUE(length == 0.0f || std::abs(length - 1.0f) < 1e-3f)
                    << "trial " << trial << " " << method_name(m) << ": normal length " << length;
            }
        }
    }
    EXPECT_GT(volumes, 300u);
    EXPECT_GT(triangles, 10000u);  // the fields are cut, not trivially empty
}

Volume small_volume() {
    Volume v;
    v.nx = v.ny = v.nz = 4;
    v.samples.resize(v.size());
    for (std::size_t s = 0; s < v.size(); ++s) v.samples[s] = float(s % 7) - 3.0f;
    return v;
}

// Each case takes a valid volume just past one bound; every method refuses it
// with a message that says which bound.
struct PastBound {
    const char* name;
    void (*spoil)(Volume&);
    const char* says;
};

const PastBound kPastBounds[] = {
    {"SampleJustAbove2To124", [](Volume& v) { v.samples[5] = above(kMaxSample); }, "2^124"},
    {"SampleMinus3e38", [](Volume& v) { v.samples[0] = -3e38f; }, "2^124"},
    {"AllSamplesPlusMinus3e38", [](Volume& v) { for (std::size_t s = 0; s < v.size(); ++s) v.samples[s] = s % 2 ? 3e38f : -3e38f; }, "2^124"},
    {"Spacing1e38", [](Volume& v) { v.spacing.y = 1e38f; }, "coordinates"},
    {"OriginJustAbove2To60", [](Volume& v) { v.origin.z = -above(float(kMaxCoordinate)); }, "coordinates"},
    {"OriginPlusExtentJustAbove2To60", [](Volume& v) { v.origin.x = float(kMaxCoordinate) - 0x1p40f * 3.0f + 0x1p37f; v.spacing.x = 0x1p40f; }, "coordinates"},
    {"HugeOrigin", [](Volume& v) { v.origin.x = 1e38f; }, "coordinates"},
    {"TinySpacing", [](Volume& v) { v.spacing.x = 1e-30f; }, "gradients"},
    {"DenormalSpacing", [](Volume& v) { v.spacing.z = std::numeric_limits<float>::denorm_min(); }, "gradients"},
    {"GradientJustAbove2To60",
     [](Volume& v) {
         v.spacing = glm::vec3(1.0f);
         v.samples.assign(v.size(), 0.0f);
         v.samples[1] = above(float(kMaxGradient));
     },
     "gradients"},
    {"NaNSample", [](Volume& v) { v.samples[3] = std::nanf(""); }, "NaN"},
    {"WrappedSampleCount", [](Volume& v) { v.nx = v.ny = std::size_t(1) << 22; v.nz = std::size_t(1) << 20; v.samples.clear(); }, "too large"},
};

class PastTheBounds : public ::testing::TestWithParam<PastBound> {};

TEST_P(PastTheBounds, EveryMethodRefusesWithTheReason) {
    Volume v = small_volume();
    ASSERT_NO_THROW(v.validate());
    GetParam().spoil(v);
    for (Method m : kAllMethods) {
        try {
            reference::extract(v, 0.5f, m);
            ADD_FAILURE() << method_name(m) << " accepted it";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(GetParam().says), std::string::npos) << e.what();
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, PastTheBounds, ::testing::ValuesIn(kPastBounds),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(PastTheBounds, AtTheBoundsIsAccepted) {
    Volume v = small_volume();
    // Samples at 2^124, a gradient of exactly 2^60, coordinates reaching 2^60.
    v.samples.assign(v.size(), kMaxSample);
    v.samples[0] = kMaxSample - 0x1p101f;
    v.spacing = glm::vec3(0x1p41f);
    v.origin = glm::vec3(float(kMaxCoordinate) - 3.0f * 0x1p41f);
    EXPECT_NO_THROW(v.validate());
    for (Method m : kAllMethods) {
        const Mesh mesh = reference::extract(v, kMaxSample, m);
        EXPECT_GT(mesh.triangle_count(), 0u) << method_name(m);
        for (const auto& p : mesh.positions) EXPECT_TRUE(finite(p));
        for (const auto& n : mesh.normals) EXPECT_TRUE(finite(n));
    }
}

TEST(ValidateIso, RefusesNonFiniteAndPast2To124) {
    EXPECT_NO_THROW(validate_iso(kMaxSample));
    EXPECT_NO_THROW(validate_iso(-kMaxSample));
    for (float iso : {above(kMaxSample), -3e38f, std::numeric_limits<float>::infinity(), std::nanf("")}) {
        try {
            validate_iso(iso);
            ADD_FAILURE() << iso << " accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("iso value"), std::string::npos) << e.what();
        }
    }
}

TEST(CheckedSizes, OverflowIsAnErrorNotAWrap) {
    const std::size_t max = std::numeric_limits<std::size_t>::max();
    EXPECT_EQ(checked_mul(1u << 20, 1u << 20, "x", "y"), std::size_t(1) << 40);
    EXPECT_THROW(checked_mul(max / 2 + 1, 2, "x", "y"), Error);
    EXPECT_THROW(checked_add(max, 1, "x", "y"), Error);
    EXPECT_THROW(checked_sample_count({std::size_t(1) << 32, std::size_t(1) << 32, 2}, "grid"), Error);
    EXPECT_THROW(checked_sample_count({max, 2, 2}, "grid"), Error);
    EXPECT_THROW(checked_sample_count({kMaxAxisSamples + 1, 2, 2}, "grid"), Error);
    EXPECT_THROW(checked_sample_count({1, 2, 2}, "grid"), Error);
    EXPECT_EQ(checked_sample_count({kMaxAxisSamples, 2, 3}, "grid"), kMaxAxisSamples * 6);
}

TEST(MemoryCheck, MoreThanPhysicalMemoryIsRefusedWithBothFigures) {
    const MemoryLimit limit = memory_limit();
    ASSERT_GT(limit.bytes, 0u);
    EXPECT_NO_THROW(require_memory(1 << 20, "small", "it"));
    try {
        require_extraction_memory({100000, 100000, 100000}, "grid 100000x100000x100000");
        ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("12000000000000000 bytes"), std::string::npos) << what;
        EXPECT_NE(what.find(std::to_string(limit.bytes) + " bytes"), std::string::npos) << what;
    }
}

#if defined(__SANITIZE_ADDRESS__)
TEST(MemoryCheck, HonoursRlimitAs) { GTEST_SKIP() << "AddressSanitizer needs an unlimited address space"; }
#else
TEST(MemoryCheck, HonoursRlimitAs) {
    // In a child, so the limit does not bind the test runner.
    const int code = test::exit_code_in_child([] {
        const rlimit as{std::size_t(1) << 30, RLIM_INFINITY};
        if (::setrlimit(RLIMIT_AS, &as) != 0) return 2;
        if (memory_limit().bytes != std::size_t(1) << 30) return 3;
        try {
            require_memory(std::size_t(2) << 30, "big", "it");
        } catch (const Error& e) {
            return std::string(e.what()).find("RLIMIT_AS") != std::string::npos ? 0 : 4;
        }
        return 5;
    });
    EXPECT_EQ(code, 0);
}
#endif

}  // namespace
}  // namespace vkiso
