// Volume checks: done once, when a volume enters the library (SPEC §1). Every
// extractor calls VolumeView::validate (the fast CPU path its own fused copy)
// and validate_iso. Also the sample types' names and copy_as_float.
#include "frame.hpp"
#include "samples.hpp"
#include "sizes.hpp"

#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vkiso {

namespace {

// %g, which std::to_string lacks: 1e+38 rather than 38 digits.
std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

}  // namespace

std::string_view sample_type_name(SampleType type) {
    switch (type) {
        case SampleType::u8: return "u8";
        case SampleType::i8: return "i8";
        case SampleType::u16: return "u16";
        case SampleType::i16: return "i16";
        case SampleType::f32: return "f32";
    }
    return "?";
}

float VolumeView::at(std::size_t i, std::size_t j, std::size_t k) const { return sample_as_float(*this, index(i, j, k)); }

void copy_as_float(const VolumeView& v, std::size_t first, std::size_t count, float* dst) {
    if (count == 0) return;  // an empty view may have no storage: memcpy's pointers must not be null
    visit_sample_type(v.type, [&](auto tag) {
        const auto* src = static_cast<const decltype(tag)*>(v.data) + first;
        if constexpr (std::is_same_v<decltype(tag), float>) std::memcpy(dst, src, count * sizeof(float));
        else std::copy(src, src + count, dst);  // exact conversion
    });
}

namespace {

// The shape checks that Volume and VolumeView share: axes, spacing, origin.
void check_grid(std::size_t nx, std::size_t ny, std::size_t nz, glm::vec3 spacing, glm::vec3 origin,
                const std::string& who, std::size_t first_plane = 0) {
    checked_sample_count({nx, ny, nz}, who);
    if (first_plane > kMaxAxisSamples - nz)
        throw Error(who + ": a slab from plane " + std::to_string(first_plane) + " of " + std::to_string(nz) +
                    " planes reaches past the " + std::to_string(kMaxAxisSamples) + " planes a grid may have");
    // A slab's coordinates reach as far as the grid's planes up to its last.
    const std::size_t n[3] = {nx, ny, first_plane + nz};
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(spacing[a]) || !(spacing[a] > 0.0f))
            throw Error(who + ": spacing along " + "xyz"[a] + " is " + number(spacing[a]) +
                        "; it must be finite and positive");
        if (!std::isfinite(origin[a])) throw Error(who + ": origin is not finite");
        // In double, where neither term can overflow.
        const double reach = std::abs(double(origin[a])) + double(spacing[a]) * double(n[a] - 1);
        if (!(reach <= kMaxCoordinate))
            throw Error(who + ": along " + "xyz"[a] + ", origin " + number(origin[a]) + " + spacing " +
                        number(spacing[a]) + " x " + std::to_string(n[a] - 1) + " reaches " + number(reach) +
                        "; coordinates are limited to +-2^60 (" + number(kMaxCoordinate) +
                        ") so vertex arithmetic stays finite");
    }
}

}  // namespace

void VolumeView::validate_shape(std::string_view name) const {
    const std::string who(name);
    check_grid(nx, ny, nz, spacing, origin, who, first_plane);
    check_frame(*this, who);
    if (!data) throw Error(who + ": has no samples (data is null)");
    // Every device reads a sample as its own type: on the GPU an imported
    // pointer's offset counts whole samples, so a misaligned one would shift
    // them all.
    const std::size_t size = sample_size(type);
    if (reinterpret_cast<std::uintptr_t>(data) % size != 0)
        throw Error(who + ": its " + std::string(sample_type_name(type)) + " samples start at an address that is not a multiple of " +
                    std::to_string(size) + " bytes; they must be aligned for their type (copy them into aligned memory first)");
}

std::pair<float, float> VolumeView::checked_range(std::string_view name) const {
    const std::string who(name);
    float lo = 0.0f, hi = 0.0f;
    if (type == SampleType::f32) {
        const float* s = static_cast<const float*>(data);
        std::size_t q = 0;
#if defined(__SSE2__)
        // Four samples a step where all are good (a branch and a chain of
        // min/max per sample cost a GPU extraction of a sparse surface a
        // tenth of its time); the loop below names the first bad one. The
        // sign of a zero extreme may differ from the loop's: no caller
        // tells the zeros apart (only the span of the range is checked).
        const __m128 limit = _mm_set1_ps(kMaxSample), magnitude = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
        if (size() >= 4) {
            __m128 lo4 = _mm_loadu_ps(s), hi4 = lo4;
            for (; q + 4 <= size(); q += 4) {
                const __m128 v = _mm_loadu_ps(s + q);
                if (_mm_movemask_ps(_mm_cmple_ps(_mm_and_ps(v, magnitude), limit)) != 0xf) break;  // NaN fails too
                lo4 = _mm_min_ps(lo4, v);
                hi4 = _mm_max_ps(hi4, v);
            }
            alignas(16) float l[4], h[4];
            _mm_store_ps(l, lo4);
            _mm_store_ps(h, hi4);
            lo = std::min({l[0], l[1], l[2], l[3]});
            hi = std::max({h[0], h[1], h[2], h[3]});
        }
#endif
        for (; q < size(); ++q) {
            const float v = s[q];
            if (!(std::abs(v) <= kMaxSample)) {
                const std::size_t i = q % nx, j = q / nx % ny, k = first_plane + q / (nx * ny);
                const std::string at = who + ": sample (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                                       std::to_string(k) + ") is ";
                if (!std::isfinite(v))
                    throw Error(at + (std::isnan(v) ? "NaN" : "infinite") + "; samples must be finite");
                throw Error(at + number(v) + "; samples are limited to +-2^124 (" + number(kMaxSample) +
                            ") so sums of 8 stay finite");
            }
            lo = q == 0 ? v : std::min(lo, v);
            hi = q == 0 ? v : std::max(hi, v);
        }
    } else {
        // Integers are finite and far within kMaxSample: only their range.
        visit_sample_type(type, [&](auto tag) {
            using T = decltype(tag);
            const T* s = static_cast<const T*>(data);
            const auto [l, h] = std::minmax_element(s, s + size());
            lo = float(*l);
            hi = float(*h);
        });
    }
    return {lo, hi};
}

void VolumeView::validate(std::string_view name) const {
    validate_shape(name);
    const std::string who(name);
    const auto [lo, hi] = checked_range(name);
    // Gradients are sample differences over the spacing (central or one-sided).
    const double range = double(hi) - double(lo);
    for (int a = 0; a < 3; ++a)
        if (!(range / double(spacing[a]) <= kMaxGradient))
            throw Error(who + ": samples span " + number(range) + " and the spacing along " + "xyz"[a] + " is " +
                        number(spacing[a]) + ", so gradients could reach " + number(range / double(spacing[a])) +
                        "; at most 2^60 (" + number(kMaxGradient) + ") keeps normals finite");
}

Volume Volume::of_type(SampleType type, std::size_t nx, std::size_t ny, std::size_t nz) {
    Volume v;
    v.nx = nx;
    v.ny = ny;
    v.nz = nz;
    v.type = type;
    const std::size_t count = checked_sample_count({nx, ny, nz}, "volume");
    if (type == SampleType::f32) v.samples.resize(count);
    else v.typed.resize(checked_mul(count, sample_size(type), "volume", "the samples"));
    return v;
}

namespace {

// That the storage of the volume's type holds nx * ny * nz samples and the
// other vector is empty: what makes its view safe to read.
void check_storage(const Volume& v, const std::string& who) {
    std::size_t count;
    if (__builtin_mul_overflow(v.nx, v.ny, &count) || __builtin_mul_overflow(count, v.nz, &count))
        checked_sample_count({v.nx, v.ny, v.nz}, who);  // throws: the product overflows
    const bool f32 = v.type == SampleType::f32;
    const std::size_t size = sample_size(v.type);
    const std::size_t held = f32 ? v.samples.size() : v.typed.size() / size;
    if (held != count || (!f32 && v.typed.size() % size != 0))
        throw Error(who + ": holds " + std::to_string(held) + " samples but " + std::to_string(v.nx) + "x" +
                    std::to_string(v.ny) + "x" + std::to_string(v.nz) + " needs " + std::to_string(count));
    if (f32 ? !v.typed.empty() : !v.samples.empty())
        throw Error(who + ": a " + std::string(sample_type_name(v.type)) + " volume keeps its samples in " +
                    (f32 ? "samples" : "typed") + ", but " + (f32 ? "typed" : "samples") + " is not empty");
}

}  // namespace

void Volume::validate_shape(std::string_view name) const {
    const std::string who(name);
    check_grid(nx, ny, nz, spacing, origin, who);
    check_frame(unchecked_view(), who);
    check_storage(*this, who);
}

VolumeView Volume::view() const {
    check_storage(*this, "volume");
    return unchecked_view();
}

void Volume::validate(std::string_view name) const {
    validate_shape(name);
    unchecked_view().validate(name);
}

void validate_iso(float iso) {
    if (!std::isfinite(iso)) throw Error("iso value must be finite");
    if (!(std::abs(iso) <= kMaxSample))
        throw Error("iso value " + number(iso) + " is beyond +-2^124 (" + number(kMaxSample) +
                    "), the range samples are limited to");
}

}  // namespace vkiso
