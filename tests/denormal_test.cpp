// Denormals decide nothing (SPEC §3, src/core/denormal.hpp): the reference
// run with the CPU flushing denormals (x86's FTZ and DAZ, as most GPUs do)
// gives the same triangles as with denormals kept, and a denormal behaves as
// the zero of its sign.
#include "denormal_fields.hpp"
#include "mesh_checks.hpp"

#include <core/denormal.hpp>
#include <reference/reference.hpp>

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <xmmintrin.h>

namespace vkiso {
namespace {

// Runs `f` with this thread's SSE arithmetic flushing denormal results to
// zero (FTZ) and reading denormal inputs as zero (DAZ).
template <class F>
auto with_flushing_cpu(F f) {
    const unsigned saved = _mm_getcsr();
    _mm_setcsr(saved | 0x8040u);  // FTZ (bit 15) | DAZ (bit 6)
    auto result = f();
    _mm_setcsr(saved);
    return result;
}

TEST(Denormals, FlushIsExactlyTheZeroOfTheSameSignBelowTheSmallestNormal) {
    EXPECT_EQ(std::bit_cast<std::uint32_t>(flush_denormal(1e-40f)), 0u);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(flush_denormal(-1e-40f)), 0x80000000u);
    EXPECT_EQ(flush_denormal(FLT_MIN), FLT_MIN);
    EXPECT_EQ(flush_denormal(-FLT_MIN), -FLT_MIN);
    EXPECT_EQ(flush_denormal(std::nextafter(FLT_MIN, 0.0f)), 0.0f);
    EXPECT_EQ(flush_denormal(1.5f), 1.5f);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(flush_denormal(-0.0f)), 0x80000000u);
}

TEST(Denormals, AFlushingCpuGivesTheSameTrianglesForEveryMethod) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
        const Volume v = test::denormal_field(13, 11, 12, seed);
        for (Method m : kAllMethods)
            for (float iso : {0.0f, -0.0f, 1e-40f, FLT_MIN}) {
                const Mesh kept = reference::extract(v, iso, m);
                const Mesh flushed = with_flushing_cpu([&] { return reference::extract(v, iso, m); });
                const std::string what = std::string(method_name(m)) + " seed " + std::to_string(seed) + " iso " +
                                         std::to_string(iso);
                EXPECT_GT(kept.triangle_count(), 0u) << what;
                EXPECT_EQ(kept.vertex_count(), flushed.vertex_count()) << what;
                EXPECT_EQ(kept.indices, flushed.indices) << what;
            }
    }
}

TEST(Denormals, ADenormalSampleIsTheZeroOfItsSign) {
    const Volume v = test::denormal_field(12, 10, 9, 7);
    Volume zeros = v;
    for (float& s : zeros.samples) s = flush_denormal(s);
    for (Method m : kAllMethods) {
        EXPECT_TRUE(test::same_bytes(reference::extract(v, 0.0f, m), reference::extract(zeros, 0.0f, m)))
            << method_name(m);
        // A denormal iso-value is zero too.
        EXPECT_TRUE(test::same_bytes(reference::extract(v, 1e-40f, m), reference::extract(v, 0.0f, m))) << method_name(m);
    }
}

}  // namespace
}  // namespace vkiso
