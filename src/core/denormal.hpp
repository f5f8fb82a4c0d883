// Denormals (SPEC §3). Most GPUs flush fp32 denormals to zero; lavapipe and
// the CPU keep them, so a sample of -1e-40 against iso 0 would be outside on
// one device and inside on another. vkiso defines the answer instead of
// inheriting the device's mode: every value that decides topology (a sample,
// a partial sum and the mean of a CCL centre, the iso-value) is flushed to a
// zero of its own sign when it is below the smallest normal float. The test
// reads the bits, so it answers the same in every denormal mode; the shaders
// repeat it in lattice.glsl.
#pragma once

#include <bit>
#include <cstdint>

namespace vkiso {

inline float flush_denormal(float x) {
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
    return (bits & 0x7f800000u) == 0u ? std::bit_cast<float>(bits & 0x80000000u) : x;
}

}  // namespace vkiso
