// How a sample is read, written once for every extractor (SPEC §1): its value
// as float, which is exact for all five sample types (integers of at most 16
// bits fit float's 24-bit significand), then flush_denormal (denormal.hpp),
// which only a float sample can need. The CPU paths read through these; the
// shaders repeat the flush in lattice.glsl.
#pragma once

#include "denormal.hpp"

#include <vkiso/vkiso.hpp>

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace vkiso {

// The C++ type of a sample type's samples.
template <SampleType T>
using sample_t = std::conditional_t<
    T == SampleType::u8, std::uint8_t,
    std::conditional_t<T == SampleType::i8, std::int8_t,
                       std::conditional_t<T == SampleType::u16, std::uint16_t,
                                          std::conditional_t<T == SampleType::i16, std::int16_t, float>>>>;

// The value a sample is read as: exact conversion, then the denormal flush.
template <class T>
inline float read_sample(T x) {
    if constexpr (std::is_same_v<T, float>) return flush_denormal(x);
    else return float(x);  // exact; no integer is a denormal
}

// Calls f(sample_t<type>{}) — a value whose type names the C++ sample
// type — so a loop can be written once for every type and compiled for each.
template <class F>
decltype(auto) visit_sample_type(SampleType type, F&& f) {
    switch (type) {
        case SampleType::u8: return f(std::uint8_t{});
        case SampleType::i8: return f(std::int8_t{});
        case SampleType::u16: return f(std::uint16_t{});
        case SampleType::i16: return f(std::int16_t{});
        case SampleType::f32: break;
    }
    return f(float{});
}

// Sample `index` of `v` as float: its exact value, denormals as they are.
inline float sample_as_float(const VolumeView& v, std::size_t index) {
    return visit_sample_type(v.type, [&](auto tag) { return float(static_cast<const decltype(tag)*>(v.data)[index]); });
}

// Sample `index` of `v` as every extractor reads it: sample_as_float, then
// the denormal flush.
inline float read_sample(const VolumeView& v, std::size_t index) { return flush_denormal(sample_as_float(v, index)); }

// Samples [first, first + count) of `v` as float at dst (exact values,
// denormals as they are, so a float volume's bytes come out unchanged).
void copy_as_float(const VolumeView& v, std::size_t first, std::size_t count, float* dst);

}  // namespace vkiso
