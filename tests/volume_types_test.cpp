// Samples in their own type (SPEC §1): a u8, i8, u16, i16 or f32 volume, owned
// or a view over the caller's array, gives byte for byte the mesh of the f32
// volume holding the same values, on the reference and the fast CPU path;
// typed views are validated; a view is read where it lies.
#include "mesh_checks.hpp"

#include <core/samples.hpp>
#include <cpu/cpu.hpp>
#include <reference/reference.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace vkiso {
namespace {

// A field of `type` (values across its whole range) and the f32 volume of
// the same values. `smooth`: a ball (a closed surface through many cells);
// else uniform noise, every case and many samples equal to the iso.
struct TypedField {
    Volume typed, as_float;
    float iso;
};

template <class T>
TypedField make_field(SampleType type, std::size_t nx, std::size_t ny, std::size_t nz, bool smooth, std::uint32_t seed) {
    const double lo = double(std::numeric_limits<T>::lowest()), hi = double(std::numeric_limits<T>::max());
    const double top = std::min(hi, 1e6), bottom = std::max(lo, -1e6);  // f32: a finite span
    TypedField f{Volume::of_type(type, nx, ny, nz), Volume::of_type(SampleType::f32, nx, ny, nz), 0.0f};
    f.typed.spacing = f.as_float.spacing = {0.75f, 1.0f, 1.5f};
    f.typed.origin = f.as_float.origin = {-3.0f, 2.0f, 0.5f};
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> level(0, 6);
    T* s = static_cast<T*>(f.typed.data());
    for (std::size_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) {
                double x;
                if (smooth) {
                    const double r = std::sqrt(std::pow(double(i) - 0.5 * double(nx - 1), 2) +
                                               std::pow(double(j) - 0.5 * double(ny - 1), 2) +
                                               std::pow(double(k) - 0.5 * double(nz - 1), 2));
                    const double t = std::clamp(r / (0.5 * double(std::min({nx, ny, nz}))), 0.0, 1.0);  // 0 in the centre
                    x = top - t * (top - bottom);
                } else {
                    x = bottom + (top - bottom) * level(rng) / 6.0;  // 7 levels: plateaus at the iso
                }
                s[f.typed.index(i, j, k)] = T(std::round(x));
            }
    for (std::size_t q = 0; q < f.typed.size(); ++q) f.as_float.samples[q] = float(s[q]);
    // Smooth: between two integers; noise: exactly the middle level.
    f.iso = smooth ? float(std::floor(0.5 * (top + bottom))) + 0.5f : float(std::round(bottom + (top - bottom) * 3 / 6.0));
    return f;
}

TypedField field_of(SampleType type, std::size_t nx, std::size_t ny, std::size_t nz, bool smooth, std::uint32_t seed) {
    return visit_sample_type(type, [&](auto tag) { return make_field<decltype(tag)>(type, nx, ny, nz, smooth, seed); });
}

TEST(VolumeTypes, EveryTypeGivesTheMeshOfItsFloatValuesOnTheReferenceAndTheCpuForEveryMethod) {
    for (SampleType type : kAllSampleTypes)
        for (bool smooth : {true, false}) {
            // Rows longer than a word of bits, odd sizes.
            const TypedField f = field_of(type, smooth ? 67 : 29, smooth ? 23 : 13, smooth ? 21 : 11, smooth, 7);
            ASSERT_EQ(f.typed.type, type);
            for (Method m : kAllMethods) {
                const std::string what = std::string(sample_type_name(type)) + (smooth ? " ball " : " noise ") +
                                         std::string(method_name(m));
                const Mesh want = reference::extract(f.as_float, f.iso, m);
                ASSERT_GT(want.triangle_count(), 20u) << what;
                EXPECT_TRUE(test::same_bytes(reference::extract(f.typed, f.iso, m), want)) << what << ": reference";
                EXPECT_TRUE(test::same_bytes(cpu::extract(f.typed, f.iso, m), want)) << what << ": cpu";
                EXPECT_TRUE(test::same_bytes(cpu::extract(f.typed, f.iso, m, 3), want)) << what << ": cpu, 3 threads";
            }
        }
}

TEST(VolumeTypes, TheLibraryEntryPointTakesATypedVolumeOnEveryCpuDevice) {
    const TypedField f = field_of(SampleType::i16, 19, 17, 15, true, 1);
    for (const char* device : {"cpu", "reference"}) {
        ExtractOptions o;
        o.method = Method::ccl, o.iso = f.iso, o.device = device;
        EXPECT_TRUE(test::same_bytes(extract(f.typed, o), extract(f.as_float, o))) << device;
    }
}

TEST(VolumeTypes, AViewOverTheCallersArrayIsReadInPlace) {
    std::vector<std::uint16_t> mine(16 * 12 * 10, 100);
    for (std::size_t k = 3; k < 7; ++k)
        for (std::size_t j = 3; j < 9; ++j)
            for (std::size_t i = 4; i < 12; ++i) mine[i + 16 * (j + 12 * k)] = 900;
    const VolumeView view{16, 12, 10, glm::vec3(1.0f), glm::vec3(0.0f), SampleType::u16, mine.data()};
    EXPECT_EQ(view.at(4, 3, 3), 900.0f);
    const Mesh box = cpu::extract(view, 500.0f, Method::mc);
    // The same view sees the caller's change: nothing was copied.
    for (std::size_t k = 3; k < 7; ++k) mine[8 + 16 * (6 + 12 * k)] = 100;
    EXPECT_EQ(view.at(8, 6, 4), 100.0f);
    const Mesh dented = cpu::extract(view, 500.0f, Method::mc);
    EXPECT_FALSE(test::same_bytes(dented, box));
    EXPECT_TRUE(test::same_bytes(reference::extract(view, 500.0f, Method::mc), dented));
    // A Volume's view is over its own storage, of either kind.
    const Volume f32 = Volume::of_type(SampleType::f32, 2, 2, 2);
    const Volume u8 = Volume::of_type(SampleType::u8, 2, 2, 2);
    EXPECT_EQ(f32.view().data, static_cast<const void*>(f32.samples.data()));
    EXPECT_EQ(u8.view().data, static_cast<const void*>(u8.typed.data()));
    EXPECT_EQ(u8.typed.size(), 8u);
    EXPECT_TRUE(u8.samples.empty());
}

TEST(VolumeTypes, SamplesReadAsTheirExactFloatValues) {
    const std::int16_t i16[8] = {-32768, 32767, -1, 0, 1, 12345, -12345, 7};
    const VolumeView v{2, 2, 2, glm::vec3(1.0f), glm::vec3(0.0f), SampleType::i16, i16};
    float out[8];
    copy_as_float(v, 0, 8, out);
    for (std::size_t q = 0; q < 8; ++q) {
        EXPECT_EQ(out[q], float(i16[q]));
        EXPECT_EQ(double(read_sample(v, q)), double(i16[q]));
    }
    // Floats keep their bits, denormals included; reading flushes them.
    const float f32[8] = {1e-40f, -1e-40f, 1.5f, -0.0f, 3.0f, 4.0f, 5.0f, 6.0f};
    const VolumeView w{2, 2, 2, glm::vec3(1.0f), glm::vec3(0.0f), SampleType::f32, f32};
    copy_as_float(w, 0, 8, out);
    EXPECT_EQ(std::memcmp(out, f32, sizeof f32), 0);
    EXPECT_EQ(read_sample(w, 0), 0.0f);
    EXPECT_TRUE(std::signbit(read_sample(w, 1)));
    EXPECT_EQ(sample_size(SampleType::u8), 1u);
    EXPECT_EQ(sample_size(SampleType::i16), 2u);
    EXPECT_EQ(sample_size(SampleType::f32), 4u);
    EXPECT_EQ(sample_type_name(SampleType::u16), "u16");
}

// The message of the error f throws, or "" when it throws none.
template <class F>
std::string error_of(F f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(VolumeTypes, TypedViewsAreValidatedByTheirRangeOverTheSpacing) {
    std::vector<std::int16_t> s(4 * 4 * 4, 0);
    s[5] = -32768, s[6] = 32767;  // the type's extremes are fine samples
    VolumeView v{4, 4, 4, glm::vec3(1.0f), glm::vec3(0.0f), SampleType::i16, s.data()};
    EXPECT_EQ(error_of([&] { v.validate("extremes"); }), "");
    // A span of 65535 over a spacing of 2^-50 makes gradients beyond 2^60.
    v.spacing = glm::vec3(1.0f, 0x1p-50f, 1.0f);
    const std::string steep = error_of([&] { v.validate("steep"); });
    EXPECT_NE(steep.find("steep: samples span 65535"), std::string::npos) << steep;
    // The fast path finds it from the range PASS 0 computes, with the same words.
    EXPECT_EQ(error_of([&] { cpu::extract(v, 0.5f, Method::mc); }), error_of([&] { v.validate(); }));
    EXPECT_EQ(error_of([&] { reference::extract(v, 0.5f, Method::mc); }), error_of([&] { v.validate(); }));
    // The same spacing over a constant volume spans nothing: accepted.
    std::fill(s.begin(), s.end(), std::int16_t(-7));
    EXPECT_EQ(error_of([&] { v.validate(); }), "");
    // No data, a bad shape.
    v.data = nullptr;
    EXPECT_NE(error_of([&] { v.validate("none"); }).find("none: has no samples"), std::string::npos);
    v.data = s.data();
    v.nz = 1;
    EXPECT_NE(error_of([&] { v.validate_shape("flat"); }).find("flat: axis z"), std::string::npos);
}

TEST(VolumeTypes, AVolumeWhoseStorageDoesNotMatchItsTypeIsRefusedBeforeAnySampleIsRead) {
    Volume v = Volume::of_type(SampleType::u16, 3, 3, 3);
    v.typed.pop_back();  // half a sample short
    EXPECT_NE(error_of([&] { v.validate("odd"); }).find("odd: holds 26 samples but 3x3x3 needs 27"), std::string::npos);
    EXPECT_NE(error_of([&] { cpu::extract(v, 0.0f, Method::mc); }).find("holds 26 samples"), std::string::npos);
    v = Volume::of_type(SampleType::u8, 3, 3, 3);
    v.samples.assign(27, 0.0f);  // floats beside u8 storage
    EXPECT_NE(error_of([&] { v.validate(); }).find("typed"), std::string::npos);
    EXPECT_NE(error_of([&] { (void)v.view(); }).find("samples is not empty"), std::string::npos);
}

TEST(VolumeTypes, NanInAFloatViewIsRefusedNamingItsIndex) {
    std::vector<float> s(3 * 3 * 3, 1.0f);
    s[1 + 3 * (2 + 3 * 1)] = std::nanf("");
    const VolumeView v{3, 3, 3, glm::vec3(1.0f), glm::vec3(0.0f), SampleType::f32, s.data()};
    const std::string what = error_of([&] { cpu::extract(v, 0.0f, Method::mt6); });
    EXPECT_NE(what.find("sample (1, 2, 1) is NaN"), std::string::npos) << what;
}

}  // namespace
}  // namespace vkiso
