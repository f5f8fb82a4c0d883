#include "stored_type.hpp"

#include <core/sizes.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

namespace vkiso::io {

namespace {

constexpr std::string_view kNames[] = {"u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64"};
constexpr std::size_t kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};

template <typename T>
T load(const unsigned char* p, bool swap) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

// A double beyond float's range becomes an infinity of its sign (a plain cast
// would be undefined behaviour there), NaN stays NaN: validate names either.
float to_float(double d) {
    if (std::isnan(d) || std::abs(d) <= double(std::numeric_limits<float>::max())) return static_cast<float>(d);
    return d > 0 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
}

template <typename T>
void convert(const unsigned char* bytes, std::size_t begin, std::size_t end, bool swap, Scale scale, float* out) {
    const bool identity = scale.slope == 1.0 && scale.inter == 0.0;
    for (std::size_t s = begin; s < end; ++s) {
        const T v = load<T>(bytes + s * sizeof(T), swap);
        // Without scaling an integer rounds to float once; with it, the double
        // result does.
        if constexpr (std::is_integral_v<T> || std::is_same_v<T, float>)
            out[s] = identity ? static_cast<float>(v) : to_float(scale.slope * double(v) + scale.inter);
        else
            out[s] = to_float(identity ? v : scale.slope * v + scale.inter);
    }
}

}  // namespace

std::string_view stored_type_name(StoredType type) { return kNames[int(type)]; }

std::optional<StoredType> parse_stored_type(std::string_view name) {
    for (int t = 0; t < 8; ++t)
        if (kNames[t] == name) return StoredType(t);
    return std::nullopt;
}

std::size_t stored_size(StoredType type) { return kSizes[int(type)]; }

std::optional<SampleType> kept_type(StoredType type, Scale scale) {
    if (scale.slope != 1.0 || scale.inter != 0.0) return std::nullopt;
    switch (type) {
        case StoredType::u8: return SampleType::u8;
        case StoredType::i8: return SampleType::i8;
        case StoredType::u16: return SampleType::u16;
        case StoredType::i16: return SampleType::i16;
        case StoredType::f32: return SampleType::f32;
        case StoredType::u32:
        case StoredType::i32:
        case StoredType::f64: break;
    }
    return std::nullopt;
}

void swap_bytes(void* data, std::size_t count, std::size_t size) {
    auto* b = static_cast<unsigned char*>(data);
    for (std::size_t s = 0; s < count; ++s, b += size) std::reverse(b, b + size);
}

void convert_samples(const unsigned char* bytes, std::size_t count, StoredType type, bool big_endian, Scale scale,
                     float* out, const ProgressFn& progress) {
    const bool swap = big_endian != (std::endian::native == std::endian::big);
    // In chunks, so a progress bar can move on a large volume.
    constexpr std::size_t kChunk = std::size_t(1) << 22;
    for (std::size_t begin = 0; begin < count; begin += kChunk) {
        const std::size_t end = std::min(count, begin + kChunk);
        switch (type) {
        case StoredType::u8: convert<std::uint8_t>(bytes, begin, end, swap, scale, out); break;
        case StoredType::i8: convert<std::int8_t>(bytes, begin, end, swap, scale, out); break;
        case StoredType::u16: convert<std::uint16_t>(bytes, begin, end, swap, scale, out); break;
        case StoredType::i16: convert<std::int16_t>(bytes, begin, end, swap, scale, out); break;
        case StoredType::u32: convert<std::uint32_t>(bytes, begin, end, swap, scale, out); break;
        case StoredType::i32: convert<std::int32_t>(bytes, begin, end, swap, scale, out); break;
        case StoredType::f32: convert<float>(bytes, begin, end, swap, scale, out); break;
        case StoredType::f64: convert<double>(bytes, begin, end, swap, scale, out); break;
        }
        if (progress) progress(double(end) / double(count));
    }
}

Extent checked_extent(const std::array<std::size_t, 3>& dims, StoredType type, const std::string& name, Scale scale,
                      std::size_t held_planes) {
    const std::size_t count = checked_sample_count(dims, name);
    const std::size_t bytes = checked_mul(count, stored_size(type), name, "the sample data");
    const std::size_t held = count / dims[2] * std::min(held_planes, dims[2]);
    // Converted samples: the stored bytes and the floats are both held at
    // once while loading. Kept ones: the stored bytes, and the volume's copy
    // unless the reader inflates into it.
    const std::size_t held_bytes = held * stored_size(type);
    const std::size_t floats = kept_type(type, scale) ? held_bytes : held * sizeof(float);
    require_memory(checked_add(held_bytes, floats, name, "the volume"), name,
                   "loading " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                       std::to_string(dims[2]) + " samples");
    return {count, bytes};
}

void require_data_size(std::size_t available, std::size_t needed, const std::string& name) {
    if (available < needed)
        throw Error(name + ": truncated: " + std::to_string(available) + " bytes of sample data, the header needs " +
                    std::to_string(needed));
    if (available > needed)
        throw Error(name + ": " + std::to_string(available) + " bytes of sample data, but the header describes " +
                    std::to_string(needed) + "; header and data disagree");
}

}  // namespace vkiso::io
